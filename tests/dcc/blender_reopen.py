# blender -b FILE.blend --python-exit-code 1 --python tests/dcc/blender_reopen.py -- FRAME
# The .blend the importer saved plays without the importer: on FRAME the particle object shows
# that frame's particles (and whitewater points, where there are), the surface has faces, and the
# volume's path is relative to the file.
import sys

import bpy

frame = int(sys.argv[sys.argv.index("--") + 1])
scene = bpy.context.scene
scene.frame_set(frame)
particles = bpy.data.objects["pbf particles"]
particles.modifiers["points"].show_viewport = False
depsgraph = bpy.context.evaluated_depsgraph_get()
shown = particles.evaluated_get(depsgraph).to_mesh()
count = len(shown.vertices)
expected = len(bpy.data.objects["pbf particles %04d" % frame].data.vertices)
faces = len(bpy.data.objects["pbf surface"].evaluated_get(depsgraph).to_mesh().polygons)
path = bpy.data.volumes["pbf volume"].filepath
print("reopened: frame %d shows %d of %d particles, surface %d faces, volume path %s" % (frame, count, expected, faces, path))
if not (count == expected > 0 and faces > 0 and path.startswith("//")):
    sys.exit(1)
# The whitewater, where the folder had it, plays too.
if "pbf whitewater" in bpy.data.objects:
    whitewater = bpy.data.objects["pbf whitewater"]
    whitewater.modifiers["points"].show_viewport = False
    shown = whitewater.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    count, expected = len(shown.vertices), len(bpy.data.objects["pbf whitewater %04d" % frame].data.vertices)
    print("reopened: frame %d shows %d of %d whitewater points" % (frame, count, expected))
    if not count == expected > 0:
        sys.exit(1)
