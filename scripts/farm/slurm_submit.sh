#!/usr/bin/env bash
# Submits a pbf simulation to Slurm as a chain of dependent chunk jobs (each resumes from the
# checkpoint the previous one wrote), then surfacing and previews as job arrays over frame ranges.
#
#   scripts/farm/slurm_submit.sh SCENE.yaml OUTDIR [options]
#     --chunk N         frames per simulation job (default 100)
#     --ranks N         MPI ranks each simulation job runs on (default 1: no MPI); the same
#                       files as one process, and a chunk may resume on another number of ranks
#     --nodes M         nodes those ranks spread over (default: as Slurm places them)
#     --launcher "…"    how a job starts its ranks (default "srun --mpi=pmix"; e.g. "mpirun")
#     --post-chunk M    frames per surface / preview array task (default 10)
#     --pbf PATH        the pbf binary the jobs run (default: pbf on PATH, else the installed
#                       PREFIX/bin/pbf beside this recipe, else build/apps/pbf)
#     --no-surface      do not submit the surface array
#     --no-preview      do not submit the preview array
#     --sbatch-args "…" extra arguments for every sbatch call (partition, account, time limit…)
#     --dry-run         print the sbatch commands instead of running them
#
# Prints the job ids. A pre-empted or failed chunk fails its dependants (afterok); resubmit the
# same command: finished chunks see their range is done and exit at once, the rest resume.
set -euo pipefail

usage() { sed -n '2,/^set /{/^#/p}' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 2 ] || usage
scene=$(realpath "$1"); out=$(realpath -m "$2"); shift 2
chunk=100 post_chunk=10 surface=1 preview=1 dry=0 extra="" ranks=1 nodes="" launcher="srun --mpi=pmix"
# pbf on PATH, else the installed one beside this recipe (PREFIX/share/pbf/farm -> PREFIX/bin),
# else the source tree's build.
here=$(dirname "$(realpath "$0")")
pbf=$(command -v pbf || true)
[ -n "$pbf" ] || { [ -x "$here/../../../bin/pbf" ] && pbf=$(realpath "$here/../../../bin/pbf"); }
[ -n "$pbf" ] || pbf=$(realpath -m "$here/../../build/apps/pbf")
while [ $# -gt 0 ]; do
  case "$1" in
    --chunk) chunk=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --nodes) nodes=$2; shift 2 ;;
    --launcher) launcher=$2; shift 2 ;;
    --post-chunk) post_chunk=$2; shift 2 ;;
    --pbf) pbf=$(realpath "$2"); shift 2 ;;
    --no-surface) surface=0; shift ;;
    --no-preview) preview=0; shift ;;
    --sbatch-args) extra=$2; shift 2 ;;
    --dry-run) dry=1; shift ;;
    *) echo "slurm_submit.sh: unknown option $1" >&2; usage ;;
  esac
done
[[ "$chunk" =~ ^[1-9][0-9]*$ && "$post_chunk" =~ ^[1-9][0-9]*$ && "$ranks" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_submit.sh: --chunk, --post-chunk and --ranks take positive integers" >&2; exit 2; }
[ -z "$nodes" ] || [[ "$nodes" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_submit.sh: --nodes takes a positive integer" >&2; exit 2; }
# A job on several ranks asks Slurm for a task per rank and starts pbf on each through the launcher.
sim_args=() start=""
if [ "$ranks" -gt 1 ]; then
  "$pbf" --version | grep -q "MPI ranks: yes" || { echo "slurm_submit.sh: $pbf was built without MPI (--ranks needs it)" >&2; exit 2; }
  sim_args=(--ntasks="$ranks")
  [ -z "$nodes" ] || sim_args+=(--nodes="$nodes")
  start="$launcher "
fi
[ -x "$pbf" ] || { echo "slurm_submit.sh: no pbf binary at $pbf (use --pbf)" >&2; exit 2; }

# The scene's last frame, as pbf itself reads it (a bad scene stops here with its message).
frames=$("$pbf" validate "$scene" | sed -n 's/^  frames: *0\.\.\([0-9]*\) .*/\1/p')
[ -n "$frames" ] || { echo "slurm_submit.sh: could not read the frame count of $scene" >&2; exit 2; }
mkdir -p "$out/logs"

submit() {  # submit ARGS... ; prints the job id
  if [ "$dry" = 1 ]; then
    echo "sbatch $*" >&2
    echo "dry$RANDOM"
  else
    # shellcheck disable=SC2086
    sbatch --parsable $extra "$@" | cut -d';' -f1
  fi
}

previous=""
first=0
while :; do
  last=$(( first + chunk < frames ? first + chunk : frames ))
  resume=""; depend=()
  if [ -n "$previous" ]; then resume="--resume"; depend=(--dependency="afterok:$previous"); fi
  previous=$(submit "${depend[@]}" "${sim_args[@]}" --job-name="pbf-sim-$first" --output="$out/logs/sim-$first-$last.log" \
    --wrap="$start'$pbf' run '$scene' -o '$out' --frames $first:$last $resume")
  echo "simulation frames $first..$last: job $previous"
  [ "$last" -lt "$frames" ] || break
  first=$last
done

tasks=$(( frames / post_chunk ))  # array indices 0..tasks cover frames 0..frames
post() {  # post NAME COMMAND
  local job
  job=$(submit --dependency="afterok:$previous" --array="0-$tasks" --job-name="pbf-$1" \
    --output="$out/logs/$1-%a.log" \
    --wrap="a=\$((SLURM_ARRAY_TASK_ID * $post_chunk)); b=\$((a + $post_chunk - 1)); [ \$b -le $frames ] || b=$frames; '$pbf' $1 '$out' --frames \$a:\$b")
  echo "$1 frames 0..$frames in $((tasks + 1)) tasks: job $job"
}
[ "$surface" = 0 ] || post surface
[ "$preview" = 0 ] || post preview
