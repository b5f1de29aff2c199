#!/usr/bin/env bash
# Surfacing benchmark: seconds per frame, peak memory, volume, area and pieces of every surface
# method (density = today's, spray = the default, anisotropic) at 100K and 1M particles
# (voxel = spacing / 2), side by side in the same run, next to OpenVDB's own tools on the same
# frame (tools::ParticlesToLevelSet spheres; a density splat + tools::levelSetRebuild).
#
#   scripts/dev/bench_surface.sh [BUILD_DIR] [FRAME_100K.vtu SPACING FRAME_1M.vtu SPACING] [-- options]
#
# Without frames it uses synthetic dam-break-like frames. Splash frames of the dam break, as
# docs/surface.md measures them (about 90 s and 8 min on 2 cores):
#   sed 's/particle_spacing: 0.025/particle_spacing: 0.0114/' scenes/dam_break.yaml > /tmp/db100k.yaml
#   nice pbf run /tmp/db100k.yaml -o /tmp/db100k --frames 20:20     # t = 0.67 s, 100K particles
#   sed 's/particle_spacing: 0.025/particle_spacing: 0.0053/' scenes/dam_break.yaml > /tmp/db1m.yaml
#   nice pbf run /tmp/db1m.yaml -o /tmp/db1m --frames 6:6           # t = 0.2 s, 1M particles
#   scripts/dev/bench_surface.sh build /tmp/db100k/particles/dam_break.0020.vtu 0.0114 \
#                                  /tmp/db1m/particles/dam_break.0006.vtu 0.0053
# BUILD_DIR defaults to ./build; the benchmark is built there if it is missing. Options after
# `--` go to pbf-bench-surface (e.g. -- --threads 2 --methods density,spray).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$here/build"
if [[ $# -gt 0 && "$1" != "--" && "$1" != *.vtu ]]; then build="$1"; shift; fi
frames=()
while [[ $# -gt 0 && "$1" != "--" ]]; do frames+=("$1"); shift; done
[[ $# -gt 0 && "$1" == "--" ]] && shift
bench="$build/bench/pbf-bench-surface"

if [[ ! -x "$bench" ]]; then
  cmake --build "$build" --target pbf-bench-surface -j2
fi

echo "# $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ ${#frames[@]} -eq 4 ]]; then
  for i in 0 2; do
    repeat=3
    echo
    nice "$bench" --frame "${frames[$i]}" --spacing "${frames[$((i + 1))]}" --repeat "$repeat" "$@"
  done
elif [[ ${#frames[@]} -eq 0 ]]; then
  for n in 100000 1000000; do
    repeat=3
    echo
    nice "$bench" --particles "$n" --repeat "$repeat" "$@"
  done
else
  echo "bench_surface.sh: give two frames, each with its spacing (FRAME_100K SPACING FRAME_1M SPACING)" >&2
  exit 2
fi
