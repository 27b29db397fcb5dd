#!/usr/bin/env bash
# The quick sweep on a real single-node SLURM cluster started for this test (issue 13):
#   1. one process: `assistopt sweep --quick` -> single/tradeoff.json;
#   2. `--emit-slurm` with 4 shards, submitted: a 4-task job array + the afterok merge job;
#      the merged results must equal the single-process ones (timings aside);
#   3. again, with shard 0 cancelled (scancel) while it runs: its resubmission and a merge
#      must give the same results, with every (point, split) recorded exactly once.
# It starts munged, slurmctld and slurmd with a temporary config and state folder (the
# set-up of docs/cluster.md), and always stops them. Exit 77 (ctest: skipped) when the
# packages are missing or when not run as root (the daemons run as root here).
# Usage: slurm_sweep_test.sh ASSISTOPT_BINARY SOURCE_DIR
set -euo pipefail
binary=$(readlink -f "$1")
source_dir=$(readlink -f "$2")
config="$source_dir/experiments/toy2d/sweeps/tradeoff.yaml"

for tool in munged slurmctld slurmd sbatch squeue scancel sinfo python3; do
  if ! command -v "$tool" > /dev/null; then
    echo "SKIPPED: '$tool' not found (scripts/setup.sh installs slurm-wlm and munge)"
    exit 77
  fi
done
if [[ $(id -u) != 0 ]]; then
  echo "SKIPPED: the test's daemons run as root (SlurmUser=root); run as root"
  exit 77
fi

T=$(mktemp -d /tmp/assistopt_slurm.XXXXXX)
chmod 755 "$T"
export SLURM_CONF="$T/slurm.conf"
stop() {
  for d in slurmd slurmctld munged; do
    if [[ -f "$T/$d.pid" ]]; then kill "$(cat "$T/$d.pid")" 2> /dev/null || true; fi
  done
  sleep 1
  for d in slurmd slurmctld munged; do
    if [[ -f "$T/$d.pid" ]]; then kill -9 "$(cat "$T/$d.pid")" 2> /dev/null || true; fi
  done
  rm -rf "$T"
}
trap stop EXIT
fail() {
  echo "FAILED: $*"
  for f in "$T"/*.log "$T"/*/slurm-*.log; do
    [[ -f "$f" ]] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  exit 1
}
# Waits (bounded) until `cond` holds.
wait_for() {
  local seconds=$1 what=$2
  shift 2
  for ((i = 0; i < seconds * 4; ++i)); do
    if "$@"; then return 0; fi
    sleep 0.25
  done
  fail "timed out after $seconds s waiting for $what"
}

# munge, with its own key and socket.
dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 status=none
chmod 0400 "$T/munge.key"
munged --key-file="$T/munge.key" --socket="$T/munge.socket" --pid-file="$T/munged.pid" \
  --log-file="$T/munged.log" --seed-file="$T/munge.seed" -f || fail "munged did not start"

host=$(hostname -s)
port=$((20000 + $$ % 20000))
mkdir -p "$T/state" "$T/spool"
cat > "$SLURM_CONF" << EOF
ClusterName=assistopt-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$T/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -i || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
node_idle() { sinfo -h -o %T 2> /dev/null | grep -q idle; }
wait_for 60 "the node to be idle" node_idle
echo "cluster up: $(sinfo -h -o '%P %D %T %c')"

queue_empty() { [[ -z $(squeue -h -o %i 2> /dev/null) ]]; }
same_results() {
  python3 - "$1" "$2" << 'EOF'
import json, sys
TIMING = {"control_ms_per_step", "seconds"}
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
def results(path):
    d = json.load(open(path))
    return strip({k: d[k] for k in ("methods", "seeds", "training_seeds", "global_set")})
a, b = results(sys.argv[1]), results(sys.argv[2])
print("results identical" if a == b else "results DIFFER")
sys.exit(0 if a == b else 1)
EOF
}
once_each() {  # every (id, split) of records.jsonl once, and as many as the single run
  python3 - "$1" "$2" << 'EOF'
import json, sys
def keys(path):
    return [(r["id"], r["split"]) for r in map(json.loads, open(path)) if r]
a, b = keys(sys.argv[1]), keys(sys.argv[2])
ok = len(set(b)) == len(b) and sorted(a) == sorted(b)
print(f"records: single {len(a)}, sharded {len(b)} ({len(set(b))} distinct)")
sys.exit(0 if ok else 1)
EOF
}

start=$(date +%s%N)
"$binary" sweep --config "$config" --quick --jobs 1 --out "$T/single" > "$T/single.log" 2>&1 ||
  fail "the single-process sweep failed"
single_ms=$((($(date +%s%N) - start) / 1000000))

# 2. Four shards and the merge on SLURM.
"$binary" sweep --config "$config" --quick --jobs 1 --out "$T/sharded" --shards 4 --emit-slurm "$T/submit.sh" \
  > /dev/null 2>&1 || fail "--emit-slurm failed"
start=$(date +%s%N)
bash "$T/submit.sh" > "$T/submit.log" 2>&1 || fail "submitting failed: $(cat "$T/submit.log")"
wait_for 300 "the shards and the merge job" queue_empty
sharded_ms=$((($(date +%s%N) - start) / 1000000))
[[ -f "$T/sharded/tradeoff.json" ]] || fail "the merge job wrote no tradeoff.json"
same_results "$T/single/tradeoff.json" "$T/sharded/tradeoff.json" || fail "sharded results differ"
once_each "$T/single/records.jsonl" "$T/sharded/records.jsonl" || fail "records lost or doubled"
echo "wall: single process ${single_ms} ms, 4 shards + merge on SLURM (2 CPUs) ${sharded_ms} ms"

# 3. Shard 0 cancelled while it runs, then resubmitted.
out="$T/killed"
"$binary" sweep --config "$config" --quick --jobs 1 --out "$out" --shards 4 --emit-slurm "$T/submit2.sh" \
  > /dev/null 2>&1 || fail "--emit-slurm failed"
bash "$T/submit2.sh" > "$T/submit2.log" 2>&1 || fail "submitting failed: $(cat "$T/submit2.log")"
array_job=$(sed -n 's/^shards: job \([0-9]*\).*/\1/p' "$T/submit2.log")
merge_job=$(sed -n 's/.*merge: job \([0-9]*\).*/\1/p' "$T/submit2.log")
[[ -n $array_job && -n $merge_job ]] || fail "no job ids in: $(cat "$T/submit2.log")"
shard0_running() { squeue -h -j "${array_job}_0" -t R -o %i 2> /dev/null | grep -q .; }
wait_for 60 "shard 0 to run" shard0_running
sleep 1
scancel "${array_job}_0"
echo "cancelled shard 0 of job $array_job with $(wc -l < "$out/records.shard-0-of-4.jsonl" 2> /dev/null || echo 0) records written"
# The merge waits on afterok, which a cancelled shard never satisfies.
others_done() { [[ -z $(squeue -h -j "$array_job" -o %i 2> /dev/null) ]]; }
wait_for 300 "the other shards" others_done
scancel "$merge_job" 2> /dev/null || true
wait_for 60 "the merge job to leave" queue_empty
again=$(sbatch --parsable --job-name=assistopt-sweep-again --output="$out/slurm-again.log" \
  --wrap="exec '$binary' sweep --config '$config' --out '$out' --jobs 1 --quick --shard 0/4")
merge2=$(sbatch --parsable --job-name=assistopt-sweep-merge --dependency=afterok:"$again" \
  --output="$out/slurm-merge2.log" --wrap="exec '$binary' sweep merge --config '$config' --out '$out' --jobs 1 --quick")
wait_for 300 "the resubmitted shard and the merge" queue_empty
[[ -f "$out/tradeoff.json" ]] || fail "the second merge wrote no tradeoff.json (jobs $again, $merge2)"
grep -q "0 models trained" "$out/slurm-merge2.log" || grep -q "(0 trained)" "$out/slurm-merge2.log" ||
  fail "the merge trained models the shards should have"
same_results "$T/single/tradeoff.json" "$out/tradeoff.json" || fail "results after the cancelled shard differ"
once_each "$T/single/records.jsonl" "$out/records.jsonl" || fail "records lost or doubled after the cancel"
echo "PASSED"
