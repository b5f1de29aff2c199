#!/usr/bin/env bash
# Exercises scripts/farm/slurm_submit.sh against a real single-node Slurm started here: munge,
# slurmctld and slurmd with a throwaway configuration, stopped again by PID on exit. Checks the
# chained chunks give the same particle files as one uninterrupted run, and that surfaces and
# previews were made for every frame, and that a chain on 2 MPI ranks (srun --mpi=pmix), its
# second chunk resumed from the first's checkpoint, writes the same bytes. Exit 77 (CTest: skipped) when Slurm is not installed or
# this is not root.
set -euo pipefail
pbf=${1:?usage: slurm_test.sh PBF_BINARY SOURCE_DIR}
src=${2:?usage: slurm_test.sh PBF_BINARY SOURCE_DIR}
for tool in slurmctld slurmd munged sbatch squeue; do
  command -v "$tool" >/dev/null || { echo "skipped: $tool not installed (apt-get install slurm-wlm munge)"; exit 77; }
done
[ "$(id -u)" = 0 ] || { echo "skipped: starting slurmd needs root"; exit 77; }

work=$(mktemp -d /tmp/pbf-slurm.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  # munged writes its seed file as it exits: wait for it (it is not this shell's child) before
  # the folder goes, or rm races that write.
  if [ -f "$work/munged.pid" ]; then
    munged_pid=$(cat "$work/munged.pid")
    kill "$munged_pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$munged_pid" 2>/dev/null || break; sleep 0.1; done
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# munge with its own key, socket and pid file, so nothing of the machine's is touched.
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munge/log" --seed-file="$work/munge/seed"

# Two TCP ports nothing on this host uses, so that two runs of this test (or a real Slurm) on one
# host do not collide.
used_ports=$(ss -Htan 2>/dev/null | awk '{print $4}' | sed 's/.*://' | sort -u)
free_port() {  # free_port [PORT_TO_AVOID]
  local port
  for _ in $(seq 200); do
    port=$(( 20000 + RANDOM % 30000 ))
    [ "$port" != "${1:-}" ] && ! grep -qx "$port" <<<"$used_ports" && { echo "$port"; return 0; }
  done
  echo "no free TCP port found" >&2
  return 1
}
ctld_port=$(free_port)
slurmd_port=$(free_port "$ctld_port")

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=pbftest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 & pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 & pids+=($!)
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 1; done
sinfo -h -o %T | grep -q idle || { echo "slurm did not come up"; tail -20 "$work"/slurm*.log; exit 1; }

cat > "$work/scene.yaml" <<SCENE
name: farm
output: { fps: 30, frames: 12, surface: { enabled: false }, preview: { width: 160, height: 90 } }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
SCENE

# A build without OpenVDB or OSMesa submits (and checks) only what it can make.
post_args=() kinds=()
if "$pbf" --version | grep -q "surfaces: OpenVDB"; then kinds+=(surface/farm.@.vdb); else post_args+=(--no-surface); fi
if "$pbf" --version | grep -q "previews: OSMesa"; then kinds+=(preview/farm.@.png); else post_args+=(--no-preview); fi
"$src/scripts/farm/slurm_submit.sh" "$work/scene.yaml" "$work/out" --chunk 5 --post-chunk 4 --pbf "$pbf" "${post_args[@]}" | tee "$work/jobs.txt"
failed() {  # failed JOBS...: prints "JOB STATE" for each job that ended without success
  local job state
  for job in "$@"; do  # an array job gives one line per task
    for state in $(scontrol show job -o "$job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' || true); do
      case "$state" in
        FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) echo "$job $state" ;;
      esac
    done
  done
}
# wait_for_jobs JOBS_TXT OUTDIR: waits for the jobs the submit script printed; a failed job fails
# the test at once (its dependants would wait forever), showing the logs' tails.
wait_for_jobs() {
  local jobs bad
  jobs=$(sed -n 's/.*: job \([0-9][0-9]*\)$/\1/p' "$1")
  [ -n "$jobs" ] || { echo "no job ids in the submit script's output"; exit 1; }
  for _ in $(seq 300); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    # shellcheck disable=SC2086
    bad=$(failed $jobs)
    [ -z "$bad" ] || { echo "jobs failed: $bad"; tail -n 20 "$2/logs/"*.log; exit 1; }
    sleep 1
  done
  [ -z "$(squeue -h)" ] || { echo "jobs did not finish"; squeue; exit 1; }
  # shellcheck disable=SC2086
  bad=$(failed $jobs)
  [ -z "$bad" ] || { echo "jobs failed: $bad"; tail -n 20 "$2/logs/"*.log; exit 1; }
}
wait_for_jobs "$work/jobs.txt" "$work/out"

"$pbf" run "$work/scene.yaml" -o "$work/whole" -q
status=0
for f in $(seq -f %04g 0 12); do
  cmp -s "$work/out/particles/farm.$f.vtu" "$work/whole/particles/farm.$f.vtu" || { echo "frame $f differs from the uninterrupted run"; status=1; }
  for kind in "${kinds[@]}"; do
    [ -s "$work/out/${kind/@/$f}" ] || { echo "missing ${kind/@/$f}"; status=1; }
  done
done
[ $status = 0 ] || { cat "$work/out/logs/"*.log; exit 1; }

# The same chain on 2 MPI ranks, where the build has MPI and Slurm its PMIx plugin.
ranks_note="no MPI chain (pbf without MPI or Slurm without PMIx)"
if "$pbf" --version | grep -q "MPI ranks: yes" && srun --mpi=list 2>&1 | grep -q pmix; then
  "$src/scripts/farm/slurm_submit.sh" "$work/scene.yaml" "$work/ranks" --chunk 6 --ranks 2 --pbf "$pbf" \
    --no-surface --no-preview | tee "$work/ranks_jobs.txt"
  wait_for_jobs "$work/ranks_jobs.txt" "$work/ranks"
  grep -q "running on 2 MPI ranks" "$work/ranks/logs/sim-0-6.log" || { echo "the chain did not run on 2 ranks"; cat "$work/ranks/logs/"*.log; exit 1; }
  for f in $(seq -f %04g 0 12); do
    cmp -s "$work/ranks/particles/farm.$f.vtu" "$work/whole/particles/farm.$f.vtu" || { echo "frame $f of the 2-rank chain differs from the one-process run"; status=1; }
  done
  [ $status = 0 ] || { cat "$work/ranks/logs/"*.log; exit 1; }
  ranks_note="a 2-rank chain (srun --mpi=pmix) equal too"
fi
echo "slurm: $(grep -c job "$work/jobs.txt") submissions, 13 frames equal to the uninterrupted run, complete: ${kinds[*]:-particles only}; $ranks_note"
