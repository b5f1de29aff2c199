# Run inside Blender:  blender -b --factory-startup --python-exit-code 1 \
#                        --python tests/dcc/blender_check.py -- OUTDIR IMPORTER.py RENDER.png REFERENCE.txt \
#                        [PADDLE_DIR RAMP_DIR]
# (REFERENCE.txt: pbf-vdb-measure's output for OUTDIR/surface/*.vdb)
# Loads a pbf output folder with the importer and checks, frame by frame, what a user would see:
# every frame's VDB and particles load, the particles sit where the PLY says (read with Blender's
# own PLY importer), the surface mesh is closed, with the volume and bounds of OpenVDB's own mesh
# of the level set, the fluid is upright and plays at the scene's fps; the default look (water
# material, sky, tank, camera); then renders one frame with Cycles on the CPU, lit. Any failed check
# raises, so Blender exits 1.
import importlib.util
import math
import numpy as np
import os
import sys
import time

import bmesh
import bpy
from mathutils import Euler, Vector

started = time.time()
arguments = sys.argv[sys.argv.index("--") + 1:]
folder, importer_path, render_path, reference_path = arguments[:4]
paddle_dir, ramp_dir = (arguments[4:6] + [None, None])[:2]
# pbf-vdb-measure's lines: FILE VOLUME MINX MINY MINZ MAXX MAXY MAXZ
with open(reference_path) as f:
    reference = {os.path.basename(l.split()[0]): [float(x) for x in l.split()[1:]] for l in f if l.strip()}
spec = importlib.util.spec_from_file_location("pbf_import", importer_path)
pbf_import = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pbf_import)

failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
resolved = pbf_import.read_scene(folder)

# Without PyYAML (Blender's own builds) the importer reads scene.yaml itself: the same result, on
# this folder's resolved scene and on the resolved text of a scene with an animated wall.
import yaml  # noqa: E402  (Debian's Blender runs the system Python, which has it)
texts = [open(os.path.join(folder, "scene.yaml")).read(), os.environ.get("PBF_RESOLVED_SCENE_2", "")]
for text in filter(None, texts):
    check(pbf_import.parse_resolved_scene(text) == yaml.safe_load(text),
          "scene.yaml read without PyYAML = PyYAML's reading (%d lines)" % len(text.splitlines()))
name = resolved["name"]
spacing = float(resolved["solver"]["particle_spacing"])
voxel = float(resolved["output"]["surface"]["voxel_size"])
made = pbf_import.import_folder(folder)
scene = bpy.context.scene
last = int(resolved["output"]["frames"])
print("import: %.2f s" % (time.time() - started))

check(scene.frame_start == 0 and scene.frame_end == last, "frame range 0..%d" % last)
check(abs(scene.render.fps / scene.render.fps_base - resolved["output"]["fps"]) < 1e-5,  # fps_base is a float32
      "fps %g" % resolved["output"]["fps"])
volume = made["volume"]
check(volume.data.velocity_grid == "vel" and volume.data.velocity_unit == "SECOND",
      "velocity grid `vel` in m/s (velocity_unit SECOND)")
check(volume.hide_render, "the raw volume does not render")

# Upright: pbf's y (up) is Blender's z.
domain = made["domain"]
corners = [domain.matrix_world @ Vector(c) for c in domain.bound_box]
z_extent = max(c.z for c in corners) - min(c.z for c in corners)
y_up = resolved["domain"]["max"][1] - resolved["domain"]["min"][1]
check(abs(z_extent - y_up) < 1e-6, "domain height along Blender z = pbf y extent %.3f m" % y_up)


def world_bounds(points):
    lo = Vector([min(p[a] for p in points) for a in range(3)])
    hi = Vector([max(p[a] for p in points) for a in range(3)])
    return lo, hi


def ply_positions_with_blender(path):
    """The PLY's vertices as Blender's own PLY importer reads them, in pbf coordinates."""
    before = set(bpy.data.objects)
    bpy.ops.import_mesh.ply(filepath=path)
    (obj,) = set(bpy.data.objects) - before
    points = [v.co.copy() for v in obj.data.vertices]
    mesh = obj.data
    bpy.data.objects.remove(obj)
    bpy.data.meshes.remove(mesh)
    return points


def to_blender(p):  # pbf y-up -> Blender z-up, what the importer's rotation must do
    return Vector((p[0], -p[2], p[1]))


def ply_vertex_records(path):
    """The PLY's vertices as its header declares them (docs/outputs.md): x y z vx vy vz density
    as float32 and id as uint32, little endian, read here without the importer's code."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    count = int(next(l.split()[2] for l in header.splitlines() if l.startswith("element vertex")))
    names = [l.split()[2] for l in header.splitlines() if l.startswith("property")]
    check(names == ["x", "y", "z", "vx", "vy", "vz", "density", "id"], "%s: vertex properties %s" % (path, names))
    return np.frombuffer(data, dtype=np.dtype([(n, "<f4") for n in names[:7]] + [("id", "<u4")]),
                         count=count, offset=end)


particles = made["particles"]
check(sorted(made["particle_frames"]) == list(range(last + 1)), "particle frames 0..%d" % last)
for f in range(last + 1):
    scene.frame_set(f)
    depsgraph = bpy.context.evaluated_depsgraph_get()

    grids = volume.evaluated_get(depsgraph).data.grids
    grids.load()
    file_name = os.path.basename(grids.frame_filepath)
    check(grids.frame == f and file_name == "%s.%04d.vdb" % (name, f) and grids.is_loaded and
          not grids.error_message, "frame %d: volume shows %s" % (f, file_name))
    check([g.name for g in grids][:1] == ["surface"] and "vel" in [g.name for g in grids],
          "frame %d: grids %s, `surface` first" % (f, [g.name for g in grids]))

    # The particle object's geometry before it turns vertices into points: this frame's particles.
    particles.modifiers["points"].show_viewport = False
    depsgraph = bpy.context.evaluated_depsgraph_get()
    shown = particles.evaluated_get(depsgraph)
    points = shown.to_mesh()
    ply = os.path.join(folder, "particles", "%s.%04d.ply" % (name, f))
    expected = [to_blender(p) for p in ply_positions_with_blender(ply)]
    got = [shown.matrix_world @ v.co for v in points.vertices]
    error = max((a - b).length for a, b in zip(got, expected)) if got else math.inf
    check(len(got) == len(expected) and len(got) > 0 and error < 1e-6,
          "frame %d: %d particles where Blender's PLY importer puts them (to %.1g m)" % (f, len(got), error))
    speed = [a.value for a in points.attributes["speed"].data]
    velocity = [a.vector.copy() for a in points.attributes["velocity"].data]
    density = [a.value for a in points.attributes["density"].data]
    ids = [a.value for a in points.attributes["particle_id"].data]
    moving = f == 0 or max(speed) > 0  # the block starts at rest
    check(len(speed) == len(got) and all(abs(s - v.length) < 1e-5 for s, v in zip(speed, velocity)) and
          ids == sorted(ids) and moving, "frame %d: attributes speed = |velocity| (max %.3f m/s), ids in order"
          % (f, max(speed) if speed else 0))
    # Each vertex's attributes are the file's values for that vertex: velocity in the object's
    # space, which its rotation turns into Blender's axes as it does the positions; density in
    # kg/m^3; the particle's id.
    records = ply_vertex_records(ply)
    rotation = shown.matrix_world.to_3x3()
    want_velocity = [to_blender((r["vx"], r["vy"], r["vz"])) for r in records]
    velocity_error = max(((rotation @ a - b).length for a, b in zip(velocity, want_velocity)), default=math.inf)
    check(len(velocity) == len(records) and velocity_error < 1e-6,
          "frame %d: velocity attribute is the file's, in Blender's axes (to %.1g m/s)" % (f, velocity_error))
    check(len(density) == len(records) and all(abs(a - float(r)) <= 1e-3 for a, r in zip(density, records["density"]))
          and min(density) > 0, "frame %d: density attribute is the file's (%.1f-%.1f kg/m^3)"
          % (f, min(density) if density else 0, max(density) if density else 0))
    check(ids == [int(i) for i in records["id"]], "frame %d: particle_id attribute is the file's id" % f)
    shown.to_mesh_clear()
    particles.modifiers["points"].show_viewport = True
    p_lo, p_hi = world_bounds(expected)

    surface = made["surface"].evaluated_get(depsgraph)
    mesh = surface.to_mesh()
    faces = len(mesh.polygons)
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.transform(surface.matrix_world)
    closed = len(bm.faces) > 0 and all(e.is_manifold for e in bm.edges) and not any(e.is_boundary for e in bm.edges)
    volume_m3 = bm.calc_volume(signed=True)
    m_lo, m_hi = world_bounds([v.co for v in bm.verts]) if bm.verts else (Vector(), Vector())
    bm.free()
    surface.to_mesh_clear()
    check(closed, "frame %d: surface mesh closed (%d faces)" % (f, faces))
    ref = reference["%s.%04d.vdb" % (name, f)]
    ref_lo, ref_hi = world_bounds([to_blender(ref[1:4]), to_blender(ref[4:7])])
    check(abs(volume_m3 / ref[0] - 1) < 1e-3,
          "frame %d: surface volume %.6f m^3, outward; OpenVDB's volumeToMesh: %.6f m^3 (N s^3: %.6f)"
          % (f, volume_m3, ref[0], len(expected) * spacing ** 3))
    print("        mesh %s..%s, OpenVDB %s..%s" % (tuple(round(x, 4) for x in m_lo), tuple(round(x, 4) for x in m_hi),
                                                 tuple(round(x, 4) for x in ref_lo), tuple(round(x, 4) for x in ref_hi)))
    shift = max(max(abs(m_lo[a] - ref_lo[a]), abs(m_hi[a] - ref_hi[a])) for a in range(3))
    check(shift < 0.01 * voxel, "frame %d: surface bounds = OpenVDB's to %.2g voxel" % (f, shift / voxel))
    out_lo, out_hi = p_lo - m_lo, m_hi - p_hi
    if f == 0:  # the resting block: its free top and side lie half a spacing beyond the particles
        check(abs(out_hi.z - spacing / 2) < 0.1 * voxel and abs(out_hi.x - spacing / 2) < 0.1 * voxel,
              "frame 0: block's free faces %.4f, %.4f m beyond the outer particles (half a spacing: %.4f)"
              % (out_hi.z, out_hi.x, spacing / 2))

check("whitewater" not in made and "pbf whitewater" not in bpy.data.objects, "no whitewater/ folder: no whitewater object")

# The default look (docs/dcc.md): clear water (Principled BSDF, transmission 1, IOR 1.33, smooth,
# with an absorbing volume inside), a Nishita sky world, a tiled tank on the domain's floor, back and
# sides on a ground plane, a sun, Filmic, and a camera that sees the whole domain.
water = bpy.data.materials["pbf water"]
bsdf = water.node_tree.nodes["Principled BSDF"]
output = water.node_tree.nodes["Material Output"]
check(bsdf.inputs["Transmission"].default_value == 1 and abs(bsdf.inputs["IOR"].default_value - 1.333) < 1e-3 and
      bsdf.inputs["Roughness"].default_value < 0.1 and output.inputs["Volume"].is_linked and
      made["surface"].data.materials[:] == [water], "the surface's water material: transmission 1, IOR 1.333, smooth, absorbing")
world = scene.world.node_tree
sky = world.nodes.get("pbf sky")
background = world.nodes["Background"]
check(sky is not None and sky.sky_type == "NISHITA" and [l.from_node for l in background.inputs["Color"].links] == [sky] and
      background.inputs["Strength"].default_value > 0.05, "a Nishita sky world")
tank = {o.name for o in made["tank"]}
check(tank == {"pbf tank floor", "pbf tank back", "pbf tank left", "pbf tank right"} and made["ground"] and
      all(not o.hide_render for o in made["tank"]) and made["sun"].data.energy > 0, "a tank, the ground and a sun: %s" % sorted(tank))
floor = made["tank"][0]
floor_top = max((floor.matrix_world @ Vector(c)).z for c in floor.bound_box)
check(abs(floor_top - min(c.z for c in corners)) < 1e-6, "the tank's floor is the domain's (z %.3f)" % floor_top)
from bpy_extras.object_utils import world_to_camera_view  # noqa: E402
seen = [world_to_camera_view(scene, made["camera"], c) for c in corners]
check(all(0 <= v.x <= 1 and 0 <= v.y <= 1 and v.z > 0 for v in seen), "the camera sees the whole domain")
check(scene.view_settings.view_transform == "Filmic" and scene.render.engine == "CYCLES", "Filmic, Cycles")

colliders = made["colliders"]
check(len(colliders) == len(resolved.get("colliders", [])), "%d colliders" % len(colliders))
for obj, c in zip(colliders, resolved.get("colliders", [])):
    lo, hi = world_bounds([obj.matrix_world @ Vector(v) for v in obj.bound_box])
    want = (c["box"]["min"], c["box"]["max"]) if "box" in c else (
        [x - c["sphere"]["radius"] for x in c["sphere"]["center"]], [x + c["sphere"]["radius"] for x in c["sphere"]["center"]])
    want_lo, want_hi = world_bounds([to_blender(want[0]), to_blender(want[1])])
    check((lo - want_lo).length < 1e-3 and (hi - want_hi).length < 1e-3, "%s where the scene puts it" % obj.name)

# One frame with Cycles on the CPU, small.
scene.frame_set(min(2, last))
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 36, 100
scene.cycles.samples = 4
scene.cycles.device = "CPU"
scene.render.filepath = os.path.abspath(render_path)
render_started = time.time()
bpy.ops.render.render(write_still=True)
image = bpy.data.images.load(scene.render.filepath)
pixels = list(image.pixels)
values = set(round(v, 3) for v in pixels[0::4])
check(tuple(image.size) == (64, 36) and len(values) > 10,
      "Cycles CPU render 64x36 of frame %d in %.1f s (%d distinct red levels)" %
      (scene.frame_current, time.time() - render_started, len(values)))
# Lit, not grey on grey (the look before: all of it 0.24-0.28): its bright parts are bright, and it
# spans a range of brightness (PNG values, 0-1).
luminance = sorted(0.2126 * r + 0.7152 * g + 0.0722 * b for r, g, b in zip(pixels[0::4], pixels[1::4], pixels[2::4]))
low, high = luminance[len(luminance) // 20], luminance[len(luminance) * 19 // 20]
check(high > 0.65 and high - low > 0.2, "the render is lit: luminance 5%%-95%% %.2f-%.2f" % (low, high))

def world_vertices(obj):
    return [obj.matrix_world @ v.co for v in obj.data.vertices]


# Moving and mesh colliders (when the two extra folders are given): the paddle (a box turned by
# keys) sits, frame by frame, where pbf's pose puts it (its corners rotated about its centre by the
# angles of colliders.csv), and the ramp (a mesh file placed by the scene) has the placed file's bounds.
if paddle_dir:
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
        err = max(min((w - g).length for g in got) for w in want)  # every corner has a vertex on it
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

print("blender check: %d failures, %.1f s" % (len(failures), time.time() - started))
if failures:
    raise SystemExit(1)
