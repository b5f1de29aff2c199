#!/usr/bin/env bash
# Seconds per preview frame (OSMesa render + PNG write) at 1280x720 for 100K and 1M particles.
# Usage: scripts/dev/bench_preview.sh [BUILD_DIR]   (default: build; builds pbf-bench-preview there)
# llvmpipe uses every core unless LP_NUM_THREADS says otherwise; the count is printed.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
cmake --build "$build" --target pbf-bench-preview >/dev/null
echo "cores: $(nproc), LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
"$build/bench/pbf-bench-preview" --particles 100000 --particles 1000000 --width 1280 --height 720 --frames 5
