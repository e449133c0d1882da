#!/usr/bin/env bash
# The cluster path on a real Slurm: a single-node cluster on loopback under a temporary folder,
# the smoke sweep as a 4-shard job array plus an afterok merge, compared bit for bit with a
# single run; then a lost shard (merge refuses, naming it), its resubmission alone, and a shard
# from another seed (refused). Daemons are stopped by PID; everything lives in $WORK.
# Needs: root, Debian's slurmctld slurmd slurm-client munge, and target/release/auger built.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
AUGER="$ROOT/target/release/auger"
SWEEP="$ROOT/sweeps/smoke.toml"
started=$(date +%s)

if ! command -v slurmctld >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge >/dev/null
fi

WORK="$(mktemp -d /tmp/auger-slurm.XXXXXX)"
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  if [[ -f /run/munge/munged.pid ]]; then kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true; fi
  sleep 1
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "slurm-test: FAIL: $*" >&2; exit 1; }

# --- a single-node cluster on loopback ---------------------------------------------------
host="$(hostname -s)"
mem=$(free -m | awk '/^Mem:/ {print int($2 * 0.8)}')
mkdir -p "$WORK"/{state,spool,log}
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=auger-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MailProg=/bin/true
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) Sockets=1 CoresPerSocket=$(nproc) ThreadsPerCore=1 RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

install -d -o munge -g munge -m 0755 /run/munge
runuser -u munge -- /usr/sbin/munged
setsid /usr/sbin/slurmctld -D -f "$SLURM_CONF" >"$WORK/log/ctld.out" 2>&1 &
PIDS+=($!)
setsid /usr/sbin/slurmd -D -f "$SLURM_CONF" >"$WORK/log/d.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
  sleep 0.5
done
sinfo -h -o %T | grep -qE '^(idle|mixed|allocated)' || { cat "$WORK"/log/*; fail "node did not come up"; }
echo "slurm-test: cluster up in $(( $(date +%s) - started )) s"

# --- a 4-shard array plus merge equals one run ------------------------------------------
"$AUGER" sweep "$SWEEP" --out "$WORK/single" >/dev/null 2>&1
"$AUGER" slurm "$SWEEP" --shards 4 --partition ci --out "$WORK/cluster" --wait \
  --sbatch-arg=--time=10 || { cat "$WORK"/cluster/logs/* || true; fail "array + merge"; }
for f in results.json instances.parquet manifest.json; do
  cmp "$WORK/single/$f" "$WORK/cluster/$f" || fail "merged $f differs from the single run"
done
for i in 0 1 2 3; do [[ -f "$WORK/cluster/shards/shard-$i/manifest.json" ]] || fail "shard $i folder"; done
echo "slurm-test: 4-shard array + merge equals a single run, bit for bit"

# --- a lost shard: merge refuses, names it, writes nothing --------------------------------
rm -rf "$WORK/cluster/shards/shard-2"
mkdir "$WORK/cluster/shards/shard-2"   # the folder of a failed task, without manifest.json
rm "$WORK/cluster/results.json"
if "$AUGER" merge "$WORK"/cluster/shards/shard-* --out "$WORK/cluster" 2>"$WORK/merge.err"; then
  fail "merge accepted a missing shard"
fi
grep -q "missing" "$WORK/merge.err" && grep -q "2/4" "$WORK/merge.err" \
  || { cat "$WORK/merge.err"; fail "the refusal does not name shard 2"; }
[[ ! -e "$WORK/cluster/results.json" ]] || fail "a refused merge wrote results.json"
echo "slurm-test: merge refuses the missing shard: $(tail -1 "$WORK/merge.err")"

# --- resubmit only that shard: the same result as a clean run ------------------------------
"$AUGER" slurm "$SWEEP" --shards 4 --only 2 --partition ci --out "$WORK/cluster" --wait >/dev/null \
  || fail "resubmitting shard 2"
cmp "$WORK/single/results.json" "$WORK/cluster/results.json" \
  || fail "results after recovery differ from the single run"
echo "slurm-test: resubmitting shard 2 alone recovers the single run's result"

# --- a shard from another seed is refused ------------------------------------------------
sed 's/^seed = .*/seed = 8/' "$SWEEP" > "$WORK/other.toml"
"$AUGER" sweep "$WORK/other.toml" --shard 1/4 --out "$WORK/foreign" >/dev/null 2>&1
if "$AUGER" merge "$WORK/cluster/shards/shard-0" "$WORK/foreign" "$WORK/cluster/shards/shard-2" \
  "$WORK/cluster/shards/shard-3" --out "$WORK/mixed" 2>"$WORK/mixed.err"; then
  fail "merge accepted a shard of another seed"
fi
grep -q "fingerprint" "$WORK/mixed.err" || { cat "$WORK/mixed.err"; fail "no fingerprint refusal"; }
echo "slurm-test: a shard from another seed is refused"
echo "slurm-test: passed in $(( $(date +%s) - started )) s"
