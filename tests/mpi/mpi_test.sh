#!/usr/bin/env bash
# One simulation across MPI ranks gives the bytes of the single-process run: a dam break with a
# collider, an emitter and a sink on 1, 2 and 3 ranks (frames, checkpoints, stats.csv but its
# seconds), a resume on another number of ranks, a rank killed mid-run (the others end within
# seconds; the last checkpoint resumes), SIGTERM to one rank (every rank checkpoints and exits 1),
# and too many ranks for the domain (exit 2).
# Exit 77 (CTest: skipped) where mpirun is missing or pbf was built without MPI.
set -euo pipefail
pbf=${1:?usage: mpi_test.sh PBF_BINARY}
command -v mpirun >/dev/null || { echo "skipped: mpirun not installed (apt-get install openmpi-bin)"; exit 77; }
"$pbf" --version | grep -q "MPI ranks: yes" || { echo "skipped: pbf built without MPI"; exit 77; }
# Root may run ranks here (CI runs as root); several ranks share this machine's cores.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=(mpirun --oversubscribe --bind-to none)

work=$(mktemp -d /tmp/pbf-mpi.XXXXXX)
trap 'rm -rf "$work"' EXIT
# The dam breaks along z, the axis the ranks' slabs cut, so the water crosses them and the cuts
# follow it.
cat > "$work/scene.yaml" <<SCENE
name: ranks
output: { fps: 30, frames: 12, checkpoint_every: 4 }
solver: { particle_spacing: 0.02 }
domain: { min: [0, 0, 0], max: [0.5, 0.6, 1.0] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.4, 0.35] }
colliders:
  - box: { min: [0.15, 0, 0.55], max: [0.35, 0.15, 0.65] }
emitters:
  - disc: { center: [0.25, 0.45, 0.9], normal: [0, -0.5, -1], radius: 0.05 }
    speed: 1.0
sinks:
  - box: { min: [-0.1, -0.1, 0.85], max: [0.6, 0.1, 1.1] }
SCENE

status=0
fail() { echo "FAIL: $*"; status=1; }
# same DIR: every particle file and checkpoint, and stats.csv but its seconds, equal the reference's.
same() {
  local dir=$1 f
  for f in "$work/one/particles/"* "$work/one/checkpoints/"*; do
    cmp -s "$f" "$dir/${f#"$work/one/"}" || { fail "$dir: ${f#"$work/one/"} differs from the single-process run"; return; }
  done
  cmp -s <(cut -d, -f1-11 "$work/one/stats.csv") <(cut -d, -f1-11 "$dir/stats.csv") ||
    fail "$dir: stats.csv differs from the single-process run"
}

"$pbf" run "$work/scene.yaml" -o "$work/one" -q
frames=$(ls "$work/one/particles/"*.vtu | wc -l)
[ "$frames" = 13 ] || fail "the single-process run wrote $frames particle files, not 13"

for n in 1 2 3; do
  "${mpi[@]}" -np $n "$pbf" run "$work/scene.yaml" -o "$work/np$n" 2> "$work/np$n.log" ||
    { fail "mpirun -np $n exited $?"; cat "$work/np$n.log"; continue; }
  same "$work/np$n"
done
grep -q "running on 3 MPI ranks" "$work/np3.log" || fail "the 3-rank run did not say it ran on 3 ranks"
grep -q "slabs moved to" "$work/np3.log" || fail "the 3-rank run's slabs never moved (rebalancing untested)"

# Frames 0..6 on 2 ranks, 6..12 resumed on 3: the checkpoint is the particles, whatever wrote it.
"${mpi[@]}" -np 2 "$pbf" run "$work/scene.yaml" -o "$work/resumed" --frames 0:6 -q
"${mpi[@]}" -np 3 "$pbf" run "$work/scene.yaml" -o "$work/resumed" --frames 6:12 --resume -q
for f in $(seq -f %04g 0 12); do
  cmp -s "$work/one/particles/ranks.$f.vtu" "$work/resumed/particles/ranks.$f.vtu" ||
    fail "frame $f of the run resumed on 3 ranks differs"
done
cmp -s "$work/one/checkpoints/ranks.0012.pbfck" "$work/resumed/checkpoints/ranks.0012.pbfck" ||
  fail "the last checkpoint of the run resumed on 3 ranks differs"

# The long run on 2 ranks, for a kill and a stop: start_long_run DIR starts it into DIR in the
# background (its mpirun: $launcher; its log: DIR.log) and returns once it wrote a checkpoint,
# with rank 1's pid in $rank_1. resumes_to_same DIR FRAME WHAT: DIR resumed on one process from
# its checkpoint FRAME writes frame FRAME + 2 as the uninterrupted run does.
sed 's/frames: 12, checkpoint_every: 4/frames: 400, checkpoint_every: 2/' "$work/scene.yaml" > "$work/long.yaml"
start_long_run() {
  "${mpi[@]}" -np 2 "$pbf" run "$work/long.yaml" -o "$1" -q > "$1.log" 2>&1 &
  launcher=$!
  for _ in $(seq 600); do
    [ -n "$(ls "$1/checkpoints" 2>/dev/null)" ] && break
    sleep 0.1
  done
  rank_1=$(pgrep -f "^$pbf run $work/long.yaml" | sort -n | tail -1)
}
resumes_to_same() {
  local to=$((10#$2 + 2)) f
  "$pbf" run "$work/long.yaml" -o "$1" --frames $((10#$2)):$to --resume -q || { fail "$3 did not resume"; return; }
  rm -rf "$work/whole"
  "$pbf" run "$work/long.yaml" -o "$work/whole" --frames 0:$to -q
  f=$(printf %04d $to)
  cmp -s "$work/whole/particles/ranks.$f.vtu" "$1/particles/ranks.$f.vtu" ||
    fail "frame $to of $3, resumed from frame $2, differs from the uninterrupted run"
}

# A rank killed mid-run: mpirun ends the others within seconds and fails; the run resumes from
# its last complete checkpoint (here on one process) to the same frames.
start_long_run "$work/killed"
[ -n "$rank_1" ] || fail "no rank of the long run to kill"
kill -KILL "$rank_1"
ended=0
for _ in $(seq 100); do
  kill -0 $launcher 2>/dev/null || { ended=1; break; }
  sleep 0.1
done
if [ $ended = 0 ]; then
  fail "the other ranks still ran 10 s after one was killed"
  kill -KILL $launcher 2>/dev/null || true
fi
if wait $launcher; then fail "mpirun exited 0 after a rank was killed"; fi
pgrep -f "^$pbf run $work/long.yaml" >/dev/null && { fail "ranks left running after the kill"; pkill -KILL -f "^$pbf run $work/long.yaml"; }
last=$(ls "$work/killed/checkpoints" | sed -n 's/^ranks\.\([0-9]*\)\.pbfck$/\1/p' | sort -n | tail -1)
if [ -n "$last" ]; then resumes_to_same "$work/killed" "$last" "the killed run"; else fail "no checkpoint left by the killed run"; fi

# SIGTERM to one rank (not rank 0) stops every rank after the frame in flight: a checkpoint,
# exit 1, the command that resumes; the run resumes (on one process) to the same frames.
start_long_run "$work/stopped"
[ -n "$rank_1" ] && kill -TERM "$rank_1"
code=0
wait $launcher || code=$?
[ $code = 1 ] || fail "SIGTERM to rank 1: mpirun exited $code, not 1"
grep -q "resume with: mpirun -np 2 pbf run" "$work/stopped.log" || { fail "SIGTERM to rank 1: no resume command"; cat "$work/stopped.log"; }
stopped=$(sed -n 's/.*checkpoint at frame \([0-9]*\).*/\1/p' "$work/stopped.log" | head -1)
if [ -n "$stopped" ]; then resumes_to_same "$work/stopped" "$stopped" "the stopped run"; else fail "SIGTERM to rank 1: no checkpoint frame named"; fi

# More ranks than the domain has layers along z (0.12 m / 0.04 m cells = 3): exit 2, one message.
sed 's/max: \[0.5, 0.6, 1.0\]/max: [0.5, 0.6, 0.12]/; s/max: \[0.5, 0.4, 0.35\]/max: [0.5, 0.4, 0.12]/' "$work/scene.yaml" |
  sed '/^colliders:/,$d' > "$work/thin.yaml"
set +e
"${mpi[@]}" -np 4 "$pbf" run "$work/thin.yaml" -o "$work/np4" -q > "$work/np4.log" 2>&1
code=$?
set -e
[ $code = 2 ] || fail "4 ranks for 3 layers exited $code, not 2"
grep -q "run at most 3 ranks" "$work/np4.log" || { fail "4 ranks: no message naming the limit"; cat "$work/np4.log"; }
[ "$(grep -c "run at most" "$work/np4.log")" = 1 ] || fail "4 ranks: the refusal was printed more than once"

[ $status = 0 ] && echo "mpi: 1, 2 and 3 ranks and a resume on 3 give the single-process bytes; a killed rank ends the run, which resumes; SIGTERM to one rank checkpoints all; 4 ranks for 3 layers refused"
exit $status
