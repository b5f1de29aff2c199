#!/usr/bin/env bash
# The pictures of docs/surface.md: one frame of a `pbf run` folder meshed by each surface method
# (`pbf mesh --method M`), the .vtp meshes rendered with ParaView's pvbatch (off-screen, under
# xvfb-run) from one camera, to docs/images/<method>.png.
#
#   scripts/dev/surface_pictures.sh RUN_DIR FRAME [BUILD_DIR] [OUT_DIR (default docs/images)]
#
# docs/surface.md uses the 100K dam break's splash (see scripts/dev/bench_surface.sh for the run):
#   scripts/dev/surface_pictures.sh /tmp/db100k 20
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
run=${1:?RUN_DIR}
frame=${2:?FRAME}
build=${3:-$here/build}
out=${4:-$here/docs/images}
mkdir -p "$out"
name=$(sed -n 's/^name: *//p' "$run/scene.yaml" | head -1)
file=$(printf '%s.%04d.vtp' "$name" "$frame")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for method in density spray anisotropic; do
  "$build/apps/pbf" mesh "$run" --frames "$frame" --method "$method" -q
  cp "$run/mesh/$file" "$work/$method.vtp"
done
PYTHONPATH=${PARAVIEW_PYTHON:-/opt/pbf/paraview-python/usr/lib/python3/dist-packages} \
  xvfb-run -a pvbatch - "$work" "$out" <<'PY'
import sys
from paraview.simple import *
work, out = sys.argv[1], sys.argv[2]
view = CreateRenderView()
view.ViewSize = [800, 450]
view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 0
for method in ("density", "spray", "anisotropic"):
    mesh = XMLPolyDataReader(FileName=[f"{work}/{method}.vtp"])
    shown = Show(mesh, view)
    shown.DiffuseColor = [0.35, 0.6, 0.9]
    shown.Specular = 0.4
    if method == "density":  # one camera for all three, framed on the first
        view.ResetCamera()
        camera = view.GetActiveCamera()
        camera.Elevation(25)
        camera.Azimuth(-35)
        view.ResetCamera()
        camera.Zoom(1.3)
    SaveScreenshot(f"{out}/{method}.png", view, ImageResolution=[800, 450])
    Hide(mesh, view)
PY
echo "wrote $out/{density,spray,anisotropic}.png"
