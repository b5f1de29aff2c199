# blender -b --factory-startup --python-exit-code 1 --python tests/dcc/blender_meshes.py -- OUTDIR IMPORTER.py REFERENCE.txt
# OUTDIR has pbf-style meshes in mesh/<name>.<FFFF>.ply (written by pbf-vdb-measure --write-ply):
# the importer shows them frame by frame, upright, closed, with OpenVDB's volume and bounds.
import importlib.util
import os
import sys

import bmesh
import bpy
from mathutils import Vector

folder, importer_path, reference_path = sys.argv[sys.argv.index("--") + 1:][:3]
spec = importlib.util.spec_from_file_location("pbf_import", importer_path)
pbf_import = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pbf_import)
with open(reference_path) as f:
    reference = {os.path.basename(l.split()[0]): [float(x) for x in l.split()[1:]] for l in f if l.strip()}

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
made = pbf_import.import_folder(folder)
name = made["name"]
failures = 0
print("meshes: surface from %s" % made.get("surface_kind"))
if made.get("surface_kind") != "pbf's meshes":
    failures += 1
for f in range(made["frames"] + 1):
    bpy.context.scene.frame_set(f)
    shown = made["surface"].evaluated_get(bpy.context.evaluated_depsgraph_get())
    bm = bmesh.new()
    bm.from_mesh(shown.to_mesh())
    bm.transform(shown.matrix_world)
    closed = len(bm.faces) > 0 and all(e.is_manifold for e in bm.edges)
    volume = bm.calc_volume(signed=True)
    lo = Vector([min(v.co[a] for v in bm.verts) for a in range(3)]) if bm.verts else Vector()
    hi = Vector([max(v.co[a] for v in bm.verts) for a in range(3)]) if bm.verts else Vector()
    bm.free()
    ref = reference["%s.%04d.vdb" % (name, f)]
    want_lo = Vector((ref[1], -ref[6], ref[2]))  # pbf (x, y, z) -> Blender (x, -z, y)
    want_hi = Vector((ref[4], -ref[3], ref[5]))
    ok = closed and abs(volume / ref[0] - 1) < 1e-4 and (lo - want_lo).length < 1e-5 and (hi - want_hi).length < 1e-5
    failures += 0 if ok else 1
    print("%s frame %d: pbf mesh closed %s, volume %.6f m^3 (OpenVDB %.6f), bounds off by %.1g m"
          % ("ok     " if ok else "FAILED ", f, closed, volume, ref[0], max((lo - want_lo).length, (hi - want_hi).length)))
print("meshes check: %d failures" % failures)
if failures:
    sys.exit(1)
