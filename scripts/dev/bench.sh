#!/usr/bin/env bash
# Solver benchmark. Prints:
#  1. the whole `pbf run` process on the 10K dam break with fixed settings (4 iterations, 2
#     substeps per frame at 30 fps, no output; start-up and kernel compilation included),
#  2. `pbf bench` with the arguments given (default: the accuracy mode at 10K, 100K and 1M).
# Timings on a shared machine are noisy: compare ratios within one run.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build}
pbf="$build/apps/pbf"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target pbf >/dev/null

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The example scene with the benchmark's fixed solver settings and no files written.
sed -e 's/^  particle_spacing: 0.025$/  particle_spacing: 0.025\n  substeps: 2\n  iterations: 4/' \
    -e 's/^  particles: .*/  particles: false/' -e 's/enabled: true/enabled: false/' \
    "$root/scenes/dam_break.yaml" > "$work/dam_break.yaml"

echo "== whole process: pbf run (10K dam break, 90 frames = 180 steps, no output)"
"$pbf" run "$work/dam_break.yaml" -o "$work/out" -q   # warm the kernel cache once
start=$(date +%s.%N)
"$pbf" run "$work/dam_break.yaml" -o "$work/out" -q
end=$(date +%s.%N)
python3 -c "s=$end-$start; print(f'  {s:.2f} s for 180 steps = {180/s:.1f} steps/s (whole process)')"

echo "== pbf bench ${*:---sizes 10k,100k,1m}"
"$pbf" bench "${@:---sizes=10k,100k,1m}"
