#!/usr/bin/env bash
# CTest: simulate tests/data/dcc/small_dam.yaml and check it with scripts/paraview/pbf_paraview.py
# in pvbatch (under xvfb-run), with a synthetic whitewater sequence (tests/dcc/make_whitewater.py)
# and without. Exit 77 (CTest SKIP) where ParaView or its Python modules are absent.
set -euo pipefail
pbf=$1 source=$2
modules=/opt/pbf/paraview-python/usr/lib/python3/dist-packages   # see scripts/install-deps.sh
for tool in pvbatch xvfb-run; do
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool is not installed (scripts/install-deps.sh)"; exit 77; }
done
[ -d "$modules/paraview" ] || { echo "SKIP: ParaView's Python modules are not in $modules (scripts/install-deps.sh)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$pbf" run "$source/tests/data/dcc/small_dam.yaml" -o "$work/out" -q
# The same folder without and with whitewater (synthetic, as pbf writes it: PLY, VTU, PVD).
cp -r "$work/out" "$work/plain"
python3 "$source/tests/dcc/make_whitewater.py" "$work/out" --vtu
# One X server for both runs (pvbatch needs GLX; Debian's ParaView has no offscreen-only build),
# its number searched from one that depends on this process. On a loaded machine Xvfb sometimes
# is not accepting connections when pvbatch starts ("bad X server connection"): that, and only
# that, is retried, with a growing pause.
for attempt in 1 2 3 4 5 6; do
  status=0
  PYTHONPATH="$modules" xvfb-run -a -n $((100 + $$ % 800 + attempt)) bash -euo pipefail -c '
    pvbatch "$1/tests/dcc/paraview_check.py" "$2/out" "$1/scripts" "$2"
    pvbatch "$1/tests/dcc/paraview_check.py" "$2/plain" "$1/scripts" "$2" | grep -E "^(FAILED|paraview check|ok .*whitewater)"
    # The command the docs give writes the state file into the folder.
    pvbatch "$1/scripts/paraview/pbf_paraview.py" "$2/out" | grep "^pbf: "' bash "$source" "$work" \
    > "$work/pvbatch.log" 2>&1 || status=$?
  cat "$work/pvbatch.log"
  grep -q "bad X server connection" "$work/pvbatch.log" || break
  echo "paraview_test: the X server was not ready (attempt $attempt), again"
  sleep "$attempt"  # under load Xvfb can refuse three quick starts in a row (seen in CI): back off
done
[ "$status" -eq 0 ] || exit 1
test -s "$work/out/small_dam.pvsm"
grep -q "small_dam whitewater" "$work/out/small_dam.pvsm"
