# pbf output folder -> ParaView, ready to play: the particle series as Point Gaussian spheres of
# radius spacing / 2 coloured by speed (|velocity|, one colour scale for the whole run), the
# whitewater series (whitewater/<name>.pvd, where pbf wrote it: spray, foam, bubbles) as white
# Point Gaussian spheres of radius spacing / 4, the colliders and the domain box, the time steps of
# the PVD on the animation bar.
#
#   pvpython scripts/paraview/pbf_paraview.py OUTDIR [--screenshot FRAME PNG]
#       writes OUTDIR/<name>.pvsm; then: paraview --state=OUTDIR/<name>.pvsm
#   PBF_DIR=OUTDIR paraview --script=scripts/paraview/pbf_paraview.py
#       opens it in the GUI directly (press Play)
# pvbatch works in place of pvpython (Debian: `xvfb-run -a pvbatch ...` without a display).
import argparse
import csv
import os
import re
import sys

from paraview.simple import (Box, Calculator, ColorBy, GetActiveViewOrCreate, GetAnimationScene,
                             GetColorTransferFunction, PVDReader, Render, ResetCamera, SaveScreenshot,
                             SaveState, Show, Sphere)


def read_scene(folder):
    """What this script needs from DIR/scene.yaml: PyYAML when present, else the few scalars."""
    path = os.path.join(folder, "scene.yaml")
    if not os.path.isfile(path):
        raise SystemExit(path + ": not found (give an output folder of `pbf run`)")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        import yaml
        return yaml.safe_load(text)
    except ImportError:  # no PyYAML: particles only, no colliders or domain box
        def number(key, default):
            m = re.search(r"^\s*" + key + r":\s*([-+0-9.eE]+)\s*$", text, re.M)
            return float(m.group(1)) if m else default
        name = re.search(r"^name:\s*(\S+)", text, re.M)
        return {"name": name.group(1) if name else "scene",
                "solver": {"particle_spacing": number("particle_spacing", 0.02)}}


def max_speed(folder):
    """Largest `max speed` of stats.csv: one colour scale for every frame."""
    path = os.path.join(folder, "stats.csv")
    if not os.path.isfile(path):
        return None
    with open(path, newline="") as f:
        speeds = [float(row["max_speed"]) for row in csv.DictReader(f)]
    return max(speeds) if speeds else None


def open_folder(folder):
    folder = os.path.abspath(folder)
    scene = read_scene(folder)
    name = scene.get("name", "scene")
    spacing = float(scene["solver"]["particle_spacing"])
    pvd = os.path.join(folder, "particles", name + ".pvd")
    if not os.path.isfile(pvd):
        raise SystemExit(pvd + ": not found (output.particles.format must include vtu)")

    view = GetActiveViewOrCreate("RenderView")
    particles = PVDReader(registrationName=name + " particles", FileName=pvd)
    speed = Calculator(registrationName="speed", Input=particles)
    speed.ResultArrayName = "speed"
    speed.Function = "mag(velocity)"
    shown = Show(speed, view)
    shown.SetRepresentationType("Point Gaussian")
    shown.GaussianRadius = spacing / 2  # particles are spheres of the lattice's half spacing
    ColorBy(shown, ("POINTS", "speed"))
    lut = GetColorTransferFunction("speed")
    top = max_speed(folder)
    if top:
        lut.RescaleTransferFunction(0.0, top)
        lut.AutomaticRescaleRangeMode = "Never"
    shown.SetScalarBarVisibility(view, True)

    # Whitewater: white points, point data velocity, type (0 spray, 1 foam, 2 bubble), age, id.
    whitewater_pvd = os.path.join(folder, "whitewater", name + ".pvd")
    if os.path.isfile(whitewater_pvd):
        whitewater = PVDReader(registrationName=name + " whitewater", FileName=whitewater_pvd)
        white = Show(whitewater, view)
        white.SetRepresentationType("Point Gaussian")
        white.GaussianRadius = spacing / 4  # half the particles' radius
        white.ColorArrayName = ["POINTS", ""]  # solid colour, not an array
        white.AmbientColor = white.DiffuseColor = [1.0, 1.0, 1.0]

    domain = scene.get("domain")
    if domain:
        box = Box(registrationName="domain")
        lo, hi = domain["min"], domain["max"]
        box.Center = [(a + b) / 2 for a, b in zip(lo, hi)]
        box.XLength, box.YLength, box.ZLength = [b - a for a, b in zip(lo, hi)]
        Show(box, view).SetRepresentationType("Outline")
    for i, c in enumerate(scene.get("colliders") or []):
        if "box" in c:
            solid = Box(registrationName="collider %d" % i)
            lo, hi = c["box"]["min"], c["box"]["max"]
            solid.Center = [(a + b) / 2 for a, b in zip(lo, hi)]
            solid.XLength, solid.YLength, solid.ZLength = [b - a for a, b in zip(lo, hi)]
        elif "sphere" in c:
            solid = Sphere(registrationName="collider %d" % i)
            solid.Center = c["sphere"]["center"]
            solid.Radius = c["sphere"]["radius"]
            solid.ThetaResolution, solid.PhiResolution = 32, 16
        elif "mesh" in c:  # the file, placed as the scene says (scale, then rotate x, y, z, then move)
            placed = c["mesh"]
            reader = OpenDataFile(placed["file"])
            solid = Transform(registrationName="collider %d" % i, Input=reader)
            solid.Transform.Scale = placed["scale"]
            solid.Transform.Rotate = placed["rotate"]
            solid.Transform.Translate = placed["translate"]
        else:  # a level set: its zero contour
            reader = OpenDataFile(c["vdb"]["file"])
            solid = Contour(registrationName="collider %d" % i, Input=reader)
            solid.Isosurfaces = [0.0]
        # Moving colliders are drawn where they are at rest; Blender's importer plays their motion
        # (colliders.csv).
        Show(solid, view)

    GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
    view.CameraViewUp = [0, 1, 0]  # pbf is y-up
    ResetCamera(view)
    Render(view)
    return name, view, particles


def main(argv):
    parser = argparse.ArgumentParser(prog="pvpython pbf_paraview.py")
    parser.add_argument("folder")
    parser.add_argument("--screenshot", nargs=2, metavar=("FRAME", "PNG"))
    args = parser.parse_args(argv)
    name, view, particles = open_folder(args.folder)
    whitewater = os.path.join(os.path.abspath(args.folder), "whitewater", name + ".pvd")
    if os.path.isfile(whitewater):
        print("pbf: whitewater %s as white points" % whitewater)
    state = os.path.join(os.path.abspath(args.folder), name + ".pvsm")
    SaveState(state)
    print("pbf: wrote %s; open it with: paraview --state=%s" % (state, state))
    if args.screenshot:
        scene = GetAnimationScene()
        times = particles.TimestepValues or [0.0]
        scene.AnimationTime = times[min(int(args.screenshot[0]), len(times) - 1)]
        SaveScreenshot(args.screenshot[1], view, ImageResolution=[640, 360])
        print("pbf: frame %s -> %s" % (args.screenshot[0], args.screenshot[1]))


if __name__ == "__main__":
    if os.environ.get("PBF_DIR") and len(sys.argv) <= 1:
        open_folder(os.environ["PBF_DIR"])  # in the GUI: paraview --script=...
    else:
        main(sys.argv[1:])
