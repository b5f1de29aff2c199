#!/usr/bin/env bash
# Regenerates tests/golden/<scene>.csv from the current build: run it deliberately, after a change
# that is meant to alter the simulation, and commit the new goldens with that change.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -G Ninja >/dev/null
cmake --build "$build" --target pbf-update-goldens
"$build/tests/pbf-update-goldens" "$root"
git -C "$root" status --short tests/golden
