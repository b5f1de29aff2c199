#!/usr/bin/env bash
# The solver's physics at the resolutions users run, as figures (pbf-physics; nothing asserted):
#   resting pools 10, 20, 40, 80 layers deep at the defaults: density error in the lower 60%,
#   top speed, surface height, iterations per step after 3 s;
#   dam breaks (Martin & Moyce's 2:1 column) at about 10K, 100K and 1M particles: energy gain
#   against the energy released, top speed, coincident particles, lists grown, the surge front.
# The CI runs small versions of the same cases (tests/physics/test_physics.cpp).
# Usage: scripts/dev/validate_physics.sh [quick|full]   (full adds the 1M dam break: hours on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build}
cmake --build "$build" --target pbf-physics >/dev/null
physics="$build/validation/pbf-physics"
mode=${1:-quick}

for layers in 10 20 40 80; do "$physics" pool layers=$layers spacing=0.015 width=8 seconds=3; done
"$physics" dam a=0.25 spacing=0.0125 depth=0.16                  # 10,400 particles
"$physics" dam a=0.4 spacing=0.0125 depth=0.6 seconds=0.6          # about 98,000
if [ "$mode" = full ]; then
  "$physics" dam a=0.4 spacing=0.00625 depth=0.6 seconds=0.6       # about 790,000
fi
