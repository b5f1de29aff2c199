#!/usr/bin/env bash
# CTest: simulate tests/data/dcc/small_dam.yaml, load it with scripts/blender/pbf_import.py in a
# headless Blender and run tests/dcc/blender_check.py; load frame 0 of scenes/dam_break.yaml (the
# quickstart's scene) from the command line; add a synthetic whitewater sequence
# (tests/dcc/make_whitewater.py) and check it (tests/dcc/blender_whitewater.py). Fails where Blender prints an "Error:" line. Exit 77
# (CTest SKIP) without blender.
set -euo pipefail
pbf=$1 source=$2 measure=$3
if ! command -v blender >/dev/null 2>&1; then
  echo "SKIP: blender is not installed (scripts/install-deps.sh installs Debian's blender)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$pbf" run "$source/tests/data/dcc/small_dam.yaml" -o "$work/out" -q
"$measure" "$work"/out/surface/*.vdb > "$work/reference.txt"
# A second resolved scene for the importer's own scene.yaml reader: an animated wall, colliders.
"$pbf" run "$source/scenes/wave_tank.yaml" -o "$work/wave" --frames 0:0 -q
export PBF_RESOLVED_SCENE_2="$(cat "$work/wave/scene.yaml")"
# Moving and mesh colliders: the paddle turned by keys, the ramp placed from its mesh file.
"$pbf" run "$source/scenes/paddle.yaml" -o "$work/paddle" --frames 0:8 -q
"$pbf" run "$source/scenes/bunny_ramp.yaml" -o "$work/ramp" --frames 0:0 -q
# Every Blender run's output, for the check at the end: Blender prints its reports (e.g. "Error:
# Could not find grid with name ...") on stdout and carries on, so --python-exit-code misses them,
# and users read such a line as a failed import.
log=$work/blender.log
start=$(date +%s.%N)
blender -b --factory-startup --python-exit-code 1 --python "$source/tests/dcc/blender_check.py" -- \
  "$work/out" "$source/scripts/blender/pbf_import.py" "$work/render.png" "$work/reference.txt" \
  "$work/paddle" "$work/ramp" 2>&1 | tee -a "$log" | grep -v '^$'
status=${PIPESTATUS[0]}
echo "blender: $(python3 -c "import time; print(f'{time.time() - $start:.1f}')") s, exit $status"
[ "$status" -eq 0 ] || exit 1

# Whitewater (spray, foam, bubbles) as pbf writes it, synthetic: from here on the folder has it.
python3 "$source/tests/dcc/make_whitewater.py" "$work/out"

# The command-line use the docs give: saves <name>.blend into the folder.
blender -b --factory-startup --python-exit-code 1 --python "$source/scripts/blender/pbf_import.py" -- \
  "$work/out" 2>&1 | tee -a "$log" | grep '^pbf: '
test -s "$work/out/small_dam.blend"
# ... and that file plays without the importer.
blender -b "$work/out/small_dam.blend" --python-exit-code 1 --python "$source/tests/dcc/blender_reopen.py" -- 3 2>&1 |
  tee -a "$log" | grep '^reopened: '
# The quickstart's dam break as it writes it: a surface without a velocity grid. Frame 0 only
# (0.3 s), with a tiny render through the command line's --render.
"$pbf" run "$source/scenes/dam_break.yaml" -o "$work/dam" --frames 0:0 -q
blender -b --factory-startup --python-exit-code 1 --python "$source/scripts/blender/pbf_import.py" -- \
  "$work/dam" --render 0 "$work/dam.png" --size 64x36 --samples 1 2>&1 | tee -a "$log" | grep '^pbf: '
test -s "$work/dam.png"

# As an add-on (installed into a throw-away home): File > Import > pbf output folder loads it.
mkdir -p "$work/home"
HOME="$work/home" blender -b --factory-startup --python-exit-code 1 --python "$source/tests/dcc/blender_addon.py" -- \
  "$source/scripts/blender/pbf_import.py" "$work/out" 2>&1 | tee -a "$log" | grep '^add-on: '

# With pbf's meshes (mesh/<name>.<FFFF>.ply; here OpenVDB's meshes of the same level sets) the
# importer shows those instead of meshing the volume.
mkdir -p "$work/out/mesh"
"$measure" --write-ply "$work/out/mesh" "$work"/out/surface/*.vdb > /dev/null
blender -b --factory-startup --python-exit-code 1 --python "$source/tests/dcc/blender_meshes.py" -- \
  "$work/out" "$source/scripts/blender/pbf_import.py" "$work/reference.txt" 2>&1 | tee -a "$log" |
  grep -E '^(ok|FAILED|meshes)'

# The whitewater: one object, per frame the file's points and attributes, rendered; none without
# the folder (the wave tank's: whitewater off). The quickstart's dam break writes real whitewater:
# its frame 0 (none yet) loads above.
test -d "$work/dam/whitewater"
blender -b --factory-startup --python-exit-code 1 --python "$source/tests/dcc/blender_whitewater.py" -- \
  "$work/out" "$source/scripts/blender/pbf_import.py" "$work/wave" 2>&1 | tee -a "$log" |
  grep -E '^(ok|FAILED|whitewater)'

if grep -E 'Error:|Could not find grid' "$log"; then
  echo "FAILED: Blender printed the error lines above while the importer ran"
  exit 1
fi
echo "no Error: lines in Blender's output"
