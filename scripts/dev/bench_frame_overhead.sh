#!/usr/bin/env bash
# Per-frame bookkeeping cost of `pbf run` as the frame count grows: a scene of 27 particles (the
# solver's share is negligible) run for FRAMES frames (default 5000); prints the mean wall-clock
# seconds per frame (stats.csv) over the first and the last 200 frames. With the PVD and
# stats.csv rewritten whole each frame the last ones cost several times the first; appended
# rows and geometric rewrites keep them equal. PBF=path/to/pbf compares another build.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
pbf=${PBF:-${BUILD_DIR:-$root/build}/apps/pbf}
frames=${1:-5000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/tiny.yaml" <<YAML
name: tiny
output: { fps: 30, frames: $frames }
solver: { particle_spacing: 0.1, substeps: 1, iterations: 1 }
domain: { min: [0, 0, 0], max: [0.8, 0.6, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.3] }
YAML
start=$(date +%s.%N)
"$pbf" run "$work/tiny.yaml" -o "$work/out" -q
end=$(date +%s.%N)
python3 - "$work/out/stats.csv" "$start" "$end" "$frames" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
sec = [float(r["seconds"]) for r in rows]
n = min(200, len(sec) // 2)
first, last = sum(sec[:n]) / n, sum(sec[-n:]) / n
print(f"{len(rows)} frames in {float(sys.argv[3]) - float(sys.argv[2]):.1f} s: "
      f"first {n} frames {first * 1e3:.2f} ms/frame, last {n} frames {last * 1e3:.2f} ms/frame "
      f"(ratio {last / first:.2f})")
PY
