#!/usr/bin/env bash
# Surfacing benchmark: seconds per frame and peak memory of pbf's VDB surfacing for 100K and 1M
# particles (voxel = spacing / 2), next to OpenVDB's own tools on the same frame in the same run
# (tools::ParticlesToLevelSet spheres; a density splat + tools::levelSetRebuild), with ratios.
#
#   scripts/bench_surface.sh [BUILD_DIR] [extra pbf-bench-surface options, e.g. --threads 2]
#
# BUILD_DIR defaults to ./build; the benchmark is built there if it is missing.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
shift || true
bench="$build/bench/pbf-bench-surface"

if [[ ! -x "$bench" ]]; then
  cmake --build "$build" --target pbf-bench-surface -j2
fi

echo "# $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for n in 100000 1000000; do
  repeat=5
  [[ $n -ge 1000000 ]] && repeat=3
  echo
  "$bench" --particles "$n" --repeat "$repeat" "$@"
done
