#!/usr/bin/env bash
# From a fresh Debian 12 machine to a finished example run: installs the packages, builds pbf
# (Release) into build/, simulates scenes/dam_break.yaml into out/dam_break/ (particles as VTU and
# PLY, a VDB surface, previews) and prints how to open each.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/apps/pbf devices
./build/apps/pbf run scenes/dam_break.yaml -o out/dam_break

out=out/dam_break
fps=$(sed -n 's/^  fps: //p' "$out/scene.yaml")
count() { find "$1" -maxdepth 1 -name "$2" | wc -l; }
# Debian: python3-paraview (pvpython) conflicts with libvtk9-dev; install-deps.sh unpacks its
# modules privately and pvbatch runs the script with them.
paraview_python=/opt/pbf/paraview-python/usr/lib/python3/dist-packages
pv="pvpython"
command -v pvpython >/dev/null 2>&1 || pv="PYTHONPATH=$paraview_python pvbatch"
cat <<TEXT

Done: $out holds $(count "$out/particles" '*.vtu') particle frames (VTU and PLY), $(count "$out/surface" '*.vdb') VDB surfaces and $(count "$out/preview" '*.png') previews.

  Blender (water surface, particles, right way up, $fps fps):
    blender --python scripts/blender/pbf_import.py -- $out
  ParaView (particles coloured by speed; press Play):
    $pv scripts/paraview/pbf_paraview.py $out && paraview --state=$out/dam_break.pvsm
    or by hand: File > Open $out/particles/dam_break.pvd, Apply, Play
  Houdini: File SOP on \$HIP/$out/surface/dam_break.\$F4.vdb and $out/particles/dam_break.\$F4.ply
  Previews as a video:
    ffmpeg -framerate $fps -i $out/preview/dam_break.%04d.png -pix_fmt yuv420p dam_break.mp4

More in docs/dcc.md.
TEXT
