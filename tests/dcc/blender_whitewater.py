# blender -b --factory-startup --python-exit-code 1 --python tests/dcc/blender_whitewater.py -- \
#     OUTDIR IMPORTER.py PLAIN_DIR
# OUTDIR has whitewater/<name>.<FFFF>.ply (tests/dcc/make_whitewater.py); PLAIN_DIR has no
# whitewater/ folder. Checks what the importer makes of the whitewater: one object "pbf whitewater"
# that shows, frame by frame, the file's points where the file puts them (upright), with the file's
# type, age, velocity and id as attributes; rendered as a point cloud of radius spacing / 8; a
# render with it is brighter than one without, and spray brighter than bubbles; a frame with no
# whitewater (element vertex 0) shows nothing; and without the folder nothing of it is made.
import importlib.util
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector

folder, importer_path, plain_dir = sys.argv[sys.argv.index("--") + 1:][:3]
spec = importlib.util.spec_from_file_location("pbf_import", importer_path)
pbf_import = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pbf_import)
failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


def whitewater_records(path):
    """The whitewater PLY's vertices as its header declares them (docs/dcc.md), read here apart from
    the importer: x y z vx vy vz float32, type uint8, age float32, id uint32, little endian, packed."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    count = int(next(l.split()[2] for l in header if l.startswith("element vertex")))
    names = [l.split()[2] for l in header if l.startswith("property")]
    check(names == ["x", "y", "z", "vx", "vy", "vz", "type", "age", "id"], "%s: properties %s" % (os.path.basename(path), names))
    record = np.dtype([(n, "<f4") for n in names[:6]] + [("type", "u1"), ("age", "<f4"), ("id", "<u4")])
    return np.frombuffer(data, dtype=record, count=count, offset=end)


def to_blender(x, y, z):  # pbf y-up -> Blender z-up
    return Vector((x, -z, y))


def clear():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


clear()
made = pbf_import.import_folder(folder)
scene = bpy.context.scene
name, spacing = made["name"], float(pbf_import.read_scene(folder)["solver"]["particle_spacing"])
files = pbf_import.frames_in(os.path.join(folder, "whitewater"), name, "ply")
ww = made.get("whitewater")
check(ww is not None and ww.name == "pbf whitewater", "whitewater object %s" % (ww.name if ww else None))
if ww is None:
    raise SystemExit(1)
check(sorted(made["whitewater_frames"]) == sorted(files) and len(files) > 2, "whitewater frames %s" % sorted(files))
check(not ww.hide_render and ww.visible_camera and not ww.hide_viewport, "whitewater is rendered by default")

counts = {}
for f in sorted(files):
    scene.frame_set(f)
    records = whitewater_records(files[f])
    counts[f] = len(records)
    # The geometry before the points modifier: this frame's vertices with their attributes.
    ww.modifiers["points"].show_viewport = False
    depsgraph = bpy.context.evaluated_depsgraph_get()
    shown = ww.evaluated_get(depsgraph)
    mesh = shown.to_mesh()
    got = [shown.matrix_world @ v.co for v in mesh.vertices]
    want = [to_blender(float(r["x"]), float(r["y"]), float(r["z"])) for r in records]
    error = max(((a - b).length for a, b in zip(got, want)), default=0.0)
    check(len(got) == len(records) and error < 1e-6,
          "frame %d: %d whitewater points where the file puts them (to %.1g m)" % (f, len(got), error))
    # (An empty frame's realized geometry has no attributes at all: [] there.)
    attributes = mesh.attributes
    kinds = [a.value for a in attributes["type"].data] if "type" in attributes else []
    ages = [a.value for a in attributes["age"].data] if "age" in attributes else []
    ids = [a.value for a in attributes["particle_id"].data] if "particle_id" in attributes else []
    velocity = [shown.matrix_world.to_3x3() @ a.vector for a in attributes["velocity"].data] if "velocity" in attributes else []
    check(kinds == [int(t) for t in records["type"]] and (not kinds or attributes["type"].data_type == "INT"),
          "frame %d: integer attribute `type` is the file's (spray %d, foam %d, bubble %d)"
          % (f, *(int(np.sum(records["type"] == k)) for k in range(3))))
    check(ages == [float(a) for a in records["age"]], "frame %d: attribute `age` is the file's" % f)
    check(ids == [int(i) for i in records["id"]], "frame %d: attribute `particle_id` is the file's id" % f)
    v_error = max(((a - to_blender(float(r["vx"]), float(r["vy"]), float(r["vz"]))).length
                   for a, r in zip(velocity or [], records)), default=0.0)
    check(len(velocity) == len(records) and v_error < 1e-6,
          "frame %d: attribute `velocity` is the file's, in Blender's axes (to %.1g m/s)" % (f, v_error))
    shown.to_mesh_clear()
    ww.modifiers["points"].show_viewport = True
    # What renders: a point cloud of the frame's points, radius spacing / 8, type and age carried.
    depsgraph = bpy.context.evaluated_depsgraph_get()
    clouds = [i.object for i in depsgraph.object_instances
              if i.is_instance and i.parent and i.parent.original == ww and i.object.type == "POINTCLOUD"]
    points = sum(len(c.data.points) for c in clouds)
    radii = {round(a.value, 9) for c in clouds for a in c.data.attributes["radius"].data}
    carried = all("type" in c.data.attributes and "age" in c.data.attributes for c in clouds)
    check(points == len(records) and (not records.size or (radii == {round(spacing / 8, 9)} and carried)),
          "frame %d: rendered as %d points of radius %s (spacing / 8 = %g) with type and age"
          % (f, points, sorted(radii), spacing / 8))
check(0 in counts.values() and max(counts.values()) > 100, "a frame without whitewater and one with %d points"
      % max(counts.values()))

# Renders, small and with a fixed seed, of the frame with the most whitewater: with it, without it
# (hidden), and with every point made a bubble (fainter than spray and foam).
busy = max(counts, key=counts.get)
scene.frame_set(busy)
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 160, 90, 100
scene.cycles.samples = 8
scene.cycles.seed = 0


def render(tag):
    scene.render.filepath = os.path.join(os.path.dirname(os.path.abspath(folder)), "whitewater_%s.png" % tag)
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(scene.render.filepath, check_existing=False)
    pixels = np.array(image.pixels[:]).reshape(-1, 4)[:, :3].sum(axis=1)
    bpy.data.images.remove(image)
    return pixels


with_ww = render("with")
ww.hide_render = True
without = render("without")
ww.hide_render = False
brighter = int(np.sum(with_ww - without > 0.3))
check(brighter > 20 and with_ww.sum() > without.sum(),
      "frame %d: %d pixels brighter with the whitewater than without (mean %.4f vs %.4f)"
      % (busy, brighter, with_ww.mean(), without.mean()))
per_frame = made["whitewater_frames"][busy].data.attributes["type"]
kept = [a.value for a in per_frame.data]
for a in per_frame.data:
    a.value = 2
made["whitewater_frames"][busy].data.update()
bubbles = render("bubbles")
for a, v in zip(per_frame.data, kept):
    a.value = v
made["whitewater_frames"][busy].data.update()
gain_all, gain_bubbles = float(np.sum(np.clip(with_ww - without, 0, None))), float(np.sum(np.clip(bubbles - without, 0, None)))
check(gain_bubbles < 0.7 * gain_all, "bubbles fainter than spray and foam: %.1f vs %.1f of added brightness"
      % (gain_bubbles, gain_all))

# Without a whitewater folder: nothing of it.
clear()
plain = pbf_import.import_folder(plain_dir)
check("whitewater" not in plain and "pbf whitewater" not in bpy.data.objects and not os.path.isdir(os.path.join(plain_dir, "whitewater")),
      "%s (no whitewater/): no whitewater object" % os.path.basename(plain_dir))

print("whitewater check: %d failures" % len(failures))
if failures:
    raise SystemExit(1)
