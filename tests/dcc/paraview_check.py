# Run with pvbatch:  pvbatch tests/dcc/paraview_check.py OUTDIR SCRIPTS_DIR WORKDIR
# Opens a pbf folder with scripts/paraview/pbf_paraview.py and checks what a ParaView user gets:
# every frame on the time bar at f / fps, Point Gaussian spheres of radius spacing / 2 coloured by
# speed = |velocity| on one scale for the run, colliders; the saved state loads again; ParaView's
# PLY reader reads the PLY particles where the VTU has them; where OUTDIR has whitewater/<name>.pvd
# (tests/dcc/make_whitewater.py), the whitewater as white Point Gaussian points of radius
# spacing / 4 with, on every frame, the whitewater PLY's points and its type, age and id arrays.
# Exits 1 on a failed check.
import math
import os
import struct
import sys

from paraview import servermanager
from paraview.simple import (Delete, FindSource, GetAnimationScene, GetDisplayProperties, GetSources, LoadState,
                             PLYReader, ResetSession, SaveScreenshot, SaveState)

folder, scripts, work = sys.argv[1:4]
sys.path.insert(0, os.path.join(scripts, "paraview"))
import pbf_paraview  # noqa: E402

failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


def ply_vertex_records(path):
    """(vx, vy, vz, density, id) of each vertex of pbf's PLY (x y z vx vy vz density as float32, id
    as uint32, little endian), read here with struct, apart from ParaView and pbf."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    count = int(next(l.split()[2] for l in data[:end].decode().splitlines() if l.startswith("element vertex")))
    return [struct.unpack_from("<7fI", data, end + 32 * i)[3:] for i in range(count)]


scene = pbf_paraview.read_scene(folder)
name, fps, last = scene["name"], scene["output"]["fps"], scene["output"]["frames"]
spacing = scene["solver"]["particle_spacing"]
name, view, reader = pbf_paraview.open_folder(folder)
speed = FindSource("speed")

times = list(reader.TimestepValues)
check(len(times) == last + 1 and all(abs(t - f / fps) < 1e-9 for f, t in enumerate(times)),
      "%d time steps at f / fps" % len(times))
check(list(GetAnimationScene().TimeKeeper.TimestepValues) == times, "the animation bar has them")
shown = GetDisplayProperties(speed, view)
check(shown.Representation == "Point Gaussian" and abs(shown.GaussianRadius - spacing / 2) < 1e-12,
      "Point Gaussian, radius %g = spacing / 2" % shown.GaussianRadius)
check(list(shown.ColorArrayName) == ["POINTS", "speed"], "coloured by speed")

top = 0.0
for f, t in enumerate(times):
    speed.UpdatePipeline(t)
    data = servermanager.Fetch(speed)
    s = data.GetPointData().GetArray("speed")
    v = data.GetPointData().GetArray("velocity")
    worst = max(abs(s.GetValue(i) - math.sqrt(sum(c * c for c in v.GetTuple3(i)))) for i in range(data.GetNumberOfPoints()))
    top = max(top, s.GetRange()[1])
    check(data.GetNumberOfPoints() > 0 and worst < 1e-5, "frame %d: %d points, speed = |velocity|" % (f, data.GetNumberOfPoints()))
    # What ParaView shows of each point is the file's: its velocity, density and id, as the PLY
    # written beside the VTU holds them.
    records = ply_vertex_records(os.path.join(folder, "particles", "%s.%04d.ply" % (name, f)))
    density, ids = data.GetPointData().GetArray("density"), data.GetPointData().GetArray("id")
    same = len(records) == data.GetNumberOfPoints() and density is not None and ids is not None and all(
        v.GetTuple3(i) == r[:3] and density.GetValue(i) == r[3] and ids.GetValue(i) == r[4]
        for i, r in enumerate(records))
    check(same, "frame %d: velocity, density and id are the particle file's, point by point" % f)
    ply = PLYReader(FileNames=[os.path.join(folder, "particles", "%s.%04d.ply" % (name, f))])
    ply.UpdatePipeline()
    ply_data = servermanager.Fetch(ply)
    check(ply_data.GetNumberOfPoints() == data.GetNumberOfPoints() and
          all(abs(a - b) < 1e-7 for a, b in zip(ply_data.GetBounds(), data.GetBounds())),
          "frame %d: ParaView's PLY reader: the same %d points, bounds %s" %
          (f, ply_data.GetNumberOfPoints(), tuple(round(b, 4) for b in ply_data.GetBounds())))
    Delete(ply)
def whitewater_records(path):
    """(x, y, z, type, age, id) of each vertex of a whitewater PLY (x y z vx vy vz float32, type
    uint8, age float32, id uint32, little endian, packed), read here with struct."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    count = int(next(l.split()[2] for l in data[:end].decode().splitlines() if l.startswith("element vertex")))
    return [struct.unpack_from("<6fBfI", data, end + 33 * i) for i in range(count)]


whitewater_pvd = os.path.join(folder, "whitewater", name + ".pvd")
whitewater = FindSource(name + " whitewater")
if os.path.isfile(whitewater_pvd):
    white = GetDisplayProperties(whitewater, view) if whitewater else None
    check(white is not None and white.Visibility == 1 and white.Representation == "Point Gaussian" and
          abs(white.GaussianRadius - spacing / 4) < 1e-12 and list(white.DiffuseColor) == [1, 1, 1] and
          white.ColorArrayName[1] == "", "whitewater shown: white Point Gaussian, radius %g = spacing / 4"
          % (white.GaussianRadius if white else -1))
    check(whitewater is not None and list(whitewater.TimestepValues) == times, "whitewater on the same time steps")
    counts = []
    for f, t in enumerate(times if whitewater else []):
        whitewater.UpdatePipeline(t)
        data = servermanager.Fetch(whitewater)
        records = whitewater_records(os.path.join(folder, "whitewater", "%s.%04d.ply" % (name, f)))
        counts.append(len(records))
        arrays = [data.GetPointData().GetArray(a) for a in ("type", "age", "id", "velocity")]
        same = data.GetNumberOfPoints() == len(records) and None not in arrays and all(
            data.GetPoint(i) == r[:3] and arrays[0].GetValue(i) == r[6] and arrays[1].GetValue(i) == r[7] and
            arrays[2].GetValue(i) == r[8] and arrays[3].GetTuple3(i) == r[3:6] for i, r in enumerate(records))
        check(same and arrays[0].GetDataTypeAsString() == "unsigned char",
              "frame %d: whitewater %d points, their positions, type (uint8: %s), age, id and velocity the PLY's"
              % (f, data.GetNumberOfPoints(), "".join(str(int(r[6])) for r in records[:9])))
    check(0 in counts and max(counts or [0]) > 100, "whitewater counts per frame %s" % counts)
else:
    check(whitewater is None, "no whitewater/%s.pvd: no whitewater source" % name)

lut_range = shown.LookupTable.RGBPoints[0], shown.LookupTable.RGBPoints[-4]
check(abs(lut_range[0]) < 1e-12 and abs(lut_range[1] - top) < 1e-3 * max(top, 1e-9),
      "one colour scale 0..%.4f m/s (max speed of the run: %.4f)" % (lut_range[1], top))
check(len([k for k in GetSources() if k[0].startswith("collider")]) == len(scene.get("colliders") or []),
      "%d colliders" % len(scene.get("colliders") or []))

png = os.path.join(work, "paraview.png")
SaveScreenshot(png, view, ImageResolution=[160, 90])
check(os.path.getsize(png) > 1000, "screenshot %s, %d bytes" % (png, os.path.getsize(png)))

state = os.path.join(work, name + ".pvsm")
SaveState(state)
ResetSession()
LoadState(state)
reloaded = [k[0] for k in GetSources()]
check((name + " particles") in reloaded and "speed" in reloaded and
      ((name + " whitewater") in reloaded) == os.path.isfile(whitewater_pvd),
      "the saved state loads again: %s" % sorted(reloaded))

print("paraview check: %d failures" % len(failures))
if failures:
    raise SystemExit("paraview check failed: " + "; ".join(failures))
