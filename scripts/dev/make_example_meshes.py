# Builds the example scenes' meshes (scenes/meshes/*.obj) with Blender, headless:
#   blender -b --factory-startup --python scripts/dev/make_example_meshes.py
# The files are committed: running the scenes needs no Blender. Every shape is made from
# primitives and a fixed displacement, so rerunning this gives the same meshes.
import math
import os
import bpy
import bmesh

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes", "meshes")
os.makedirs(out, exist_ok=True)


def clear():
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()


def export(name):
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.wm.obj_export(filepath=os.path.join(out, name), export_selected_objects=True, export_materials=False,
                          export_uv=False, export_normals=False, forward_axis="NEGATIVE_Z", up_axis="Y")
    print("wrote", name)


# A rock: an icosphere pushed in and out by a few fixed waves, flattened, about 0.24 m across.
clear()
bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=0.12)
rock = bpy.context.active_object
for v in rock.data.vertices:
    x, y, z = v.co
    bump = 1 + 0.18 * math.sin(5.1 * x / 0.12 + 0.7) * math.cos(4.3 * y / 0.12) + 0.1 * math.sin(7.7 * z / 0.12 + 1.3)
    v.co = (x * bump * 1.2, y * bump * 0.9, z * bump)
export("rock.obj")

# A bunny of metaballs (body, head, two ears, a tail), meshed and made one closed surface.
clear()
bpy.ops.object.metaball_add(type="BALL", radius=1.0, location=(0, 0, 0))
ball = bpy.context.active_object
meta = ball.data
meta.resolution = 0.06
meta.elements[0].co = (0, 0, 0)
meta.elements[0].radius = 0.75
meta.elements[0].type = "ELLIPSOID"
meta.elements[0].size_x, meta.elements[0].size_y, meta.elements[0].size_z = 1.3, 1.0, 1.0
for co, r, kind, size in [((0.5, 0.0, 0.42), 0.55, "BALL", None),
                          ((0.45, 0.14, 0.8), 0.32, "ELLIPSOID", (0.4, 0.6, 1.6)),
                          ((0.62, -0.14, 0.8), 0.32, "ELLIPSOID", (0.4, 0.6, 1.6)),
                          ((-0.62, 0.0, 0.1), 0.32, "BALL", None)]:
    e = meta.elements.new()
    e.co, e.radius, e.type = co, r, kind
    if size:
        e.size_x, e.size_y, e.size_z = size
bpy.ops.object.convert(target="MESH")
bunny = bpy.context.active_object
bunny.scale = (0.1, 0.1, 0.1)
bpy.ops.object.transform_apply(scale=True)
export("bunny.obj")

# A ramp: a wedge 0.8 m long (x), 0.4 m wide (z), rising to 0.3 m (y) at x = 0; written directly
# in pbf's axes (y up), six vertices and five faces, closed and outward.
verts = [(0, 0, 0), (0.8, 0, 0), (0.8, 0, 0.4), (0, 0, 0.4), (0, 0.3, 0), (0, 0.3, 0.4)]
faces = [(1, 2, 3, 4), (1, 4, 6, 5), (2, 5, 6, 3), (1, 5, 2), (4, 3, 6)]  # 1-based, counter-clockwise seen from outside
with open(os.path.join(out, "ramp.obj"), "w") as f:
    f.write("# pbf example ramp (scripts/dev/make_example_meshes.py)\n")
    for v in verts:
        f.write("v %g %g %g\n" % v)
    for face in faces:
        f.write("f " + " ".join(str(k) for k in face) + "\n")
print("wrote ramp.obj")
