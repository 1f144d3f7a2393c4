#!/usr/bin/env bash
# End-to-end Slurm test of `granclust sweep`: starts a one-node Slurm cluster on
# localhost (munged + slurmctld + slurmd, all configured in a temp folder), plans
# the 4-point quick grid, submits the job array printed by `granclust sweep slurm`,
# waits for it, collects the dataset and checks that it has 4 rows.
#
#   scripts/slurm-test.sh                  # builds target/release/granclust first
#   GRANCLUST=/path/to/granclust scripts/slurm-test.sh
#
# Needs Debian's slurm-wlm and munge (installed with apt-get when missing and
# running as root) and root, because slurmd launches the tasks. Ports: env
# SLURM_TEST_PORT (slurmctld; slurmd uses +1). Default: 16817. Grid: env
# SLURM_TEST_GRID (4 points expected). Default: configs/quick.toml.
# Keeps the temp folder on failure (its path is printed) for the logs.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)
PORT=${SLURM_TEST_PORT:-16817}
TIMEOUT_S=${SLURM_TEST_TIMEOUT_S:-900}
GRID=${SLURM_TEST_GRID:-configs/quick.toml}

say() { printf 'slurm-test: %s\n' "$*"; }
die() { say "FAILED: $*"; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    [ "$(id -u)" = 0 ] || die "slurm-wlm and munge are not installed; run: sudo apt-get install -y slurm-wlm munge"
    say "installing slurm-wlm and munge"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
[ "$(id -u)" = 0 ] || die "run as root: slurmd must be able to launch the array tasks"

if [ -z "${GRANCLUST:-}" ]; then
    say "building granclust (release)"
    cargo build --release -p granclust
    GRANCLUST="${CARGO_TARGET_DIR:-$ROOT/target}/release/granclust"
fi
[ -x "$GRANCLUST" ] || die "no granclust binary at $GRANCLUST"

T=$(mktemp -d /tmp/granclust-slurm-test.XXXXXX)
PIDS=()
cleanup() {
    rc=$?
    for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
    for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
    if [ "$rc" = 0 ]; then rm -rf "$T"; else say "logs kept in $T"; fi
}
trap cleanup EXIT
mkdir -p "$T"/{state,spool,munge}
chmod 700 "$T/munge"

# munge: a fresh key and a private socket, so the host's munge is not touched.
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged --foreground --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.sock" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
    --seed-file="$T/munge/munged.seed" >"$T/munge/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$T/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$T/munge/munge.sock" ] || die "munged did not start (see $T/munge/munged.log)"

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
export SLURM_CONF="$T/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=granclust-test
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.sock
CredType=cred/munge
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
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
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

START=$(date +%s)
slurmctld -D -c -f "$SLURM_CONF" >"$T/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$HOST" >"$T/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
    state=$(sinfo -h -n "$HOST" -o '%t' 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.3
done
[ "$state" = idle ] || die "the node did not come up (state '$state'; see $T/slurmctld.log, $T/slurmd.log)"
say "one-node cluster up in $(( $(date +%s) - START )) s: $HOST, $CPUS CPUs"

DIR="$T/sweep"
"$GRANCLUST" sweep plan --grid "$GRID" --dir "$DIR"
"$GRANCLUST" sweep slurm --dir "$DIR" --partition test --time 00:15:00 --cpus 1 \
    --max-parallel "$CPUS" >"$T/quick.sbatch"
say "submitting:"; sed 's/^/    /' "$T/quick.sbatch"
SUBMIT=$(date +%s)
timeout "$TIMEOUT_S" sbatch --wait "$T/quick.sbatch" || say "sbatch --wait returned $? (a task failed?)"
say "array finished in $(( $(date +%s) - SUBMIT )) s"
for f in "$DIR"/slurm/*.out; do say "task log $(basename "$f"):"; sed 's/^/    /' "$f"; done

"$GRANCLUST" sweep status --dir "$DIR"
"$GRANCLUST" sweep collect --dir "$DIR" --out "$T/quick.csv" --complete \
    || die "the sweep is not complete"
ROWS=$(($(wc -l <"$T/quick.csv") - 1))
sed 's/^/    /' "$T/quick.csv"
[ "$ROWS" = 4 ] || die "expected 4 dataset rows, got $ROWS"
say "OK: 4 rows collected through Slurm in $(( $(date +%s) - START )) s in all"
