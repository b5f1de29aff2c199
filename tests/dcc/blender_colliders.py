# Run inside Blender:  blender -b --factory-startup --python-exit-code 1 \
#                        --python tests/dcc/blender_colliders.py -- IMPORTER.py PADDLE_DIR RAMP_DIR
# Moving and mesh colliders as the importer builds them: the paddle (a box turned by keys) sits,
# frame by frame, where pbf's pose puts it (its corners rotated about its centre by the angles of
# colliders.csv), and the ramp (a mesh file placed by the scene) has the placed file's bounds.
import importlib.util
import math
import sys

import bpy
from mathutils import Euler, Vector

importer_path, paddle_dir, ramp_dir = sys.argv[sys.argv.index("--") + 1:][:3]
spec = importlib.util.spec_from_file_location("pbf_import", importer_path)
pbf_import = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pbf_import)
failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


def to_blender(p):  # pbf y-up -> Blender z-up
    return Vector((p[0], -p[2], p[1]))


def world_vertices(obj):
    return [obj.matrix_world @ v.co for v in obj.data.vertices]


for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
made = pbf_import.import_folder(paddle_dir)
resolved = pbf_import.read_scene(paddle_dir)
box = resolved["colliders"][0]["box"]
lo, hi = Vector(box["min"]), Vector(box["max"])
pivot = (lo + hi) / 2
motion = pbf_import.read_collider_motion(paddle_dir)[0]
scene = bpy.context.scene
for f in sorted(motion):
    scene.frame_set(f)
    origin, degrees = motion[f]
    r = Euler([math.radians(d) for d in degrees], "XYZ").to_matrix()
    want = [to_blender(r @ (Vector(corner) - pivot) + Vector(origin))
            for corner in [(x, y, z) for x in (lo.x, hi.x) for y in (lo.y, hi.y) for z in (lo.z, hi.z)]]
    got = world_vertices(made["colliders"][0])
    err = max(min((w - g).length for g in got) for w in want + [])  # every corner has a vertex on it
    err = max(err, max(min((g - w).length for w in want) for g in got))  # and every vertex is a corner
    check(err < 1e-4, "frame %d: the paddle turned %.1f degrees, corners where pbf puts them (%.1g m)" % (f, degrees[1], err))
check(len(motion) >= 6 and abs(motion[max(motion)][1][1]) > 5, "the paddle really turns")

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
made = pbf_import.import_folder(ramp_dir)
points = world_vertices(made["colliders"][0])
lo = Vector([min(p[a] for p in points) for a in range(3)])
hi = Vector([max(p[a] for p in points) for a in range(3)])
want_lo, want_hi = to_blender((0.05, 0, 0.5)), to_blender((0.85, 0.3, 0.1))  # ramp.obj moved by (0.05, 0, 0.1)
check((lo - Vector([min(a, b) for a, b in zip(want_lo, want_hi)])).length < 1e-5 and
      (hi - Vector([max(a, b) for a, b in zip(want_lo, want_hi)])).length < 1e-5,
      "the ramp mesh where the scene places it: %s..%s" % (tuple(round(c, 3) for c in lo), tuple(round(c, 3) for c in hi)))
check(len(points) == 6, "the ramp's six vertices")

print("blender colliders: %d failures" % len(failures))
if failures:
    raise SystemExit(1)
