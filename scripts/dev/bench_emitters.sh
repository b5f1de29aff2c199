#!/usr/bin/env bash
# Steps per second of scenes/fountain.yaml with its emitter and sink and without them (fixed mode:
# 4 iterations, 2 substeps per frame), and what injection and sinks cost per step on the device.
# Usage: scripts/dev/bench_emitters.sh [BUILD_DIR] [FRAMES]   (default: build, 60 frames)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
cmake --build "$build" --target pbf-bench-emitters >/dev/null
"$build/bench/pbf-bench-emitters" "$root/scenes/fountain.yaml" "${2:-60}"
