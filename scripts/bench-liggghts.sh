#!/usr/bin/env bash
# Side-by-side throughput of granclust and LIGGGHTS 3.8 on the VIP-Gran cell:
# same N, δt (granclust's auto δt), number of periods (both from a fresh insertion),
# A, θ and number of cores; prints particle-steps/s of each and the ratio.
#
#   scripts/bench-liggghts.sh [N=5643] [PERIODS=1] [THREADS=2]
#
# Needs `liggghts` (apt-get install -y liggghts) and, for THREADS > 1, mpirun.
# The machine may be shared: the load average is printed before and after each run.
set -euo pipefail
N=${1:-5643}
PERIODS=${2:-1}
THREADS=${3:-2}
A=0.005          # m
THETA_PI=1       # θ/π
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEER="$ROOT/peers/liggghts"
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
command -v liggghts >/dev/null || { echo "liggghts not found: apt-get install -y liggghts" >&2; exit 2; }
[ -f "$PEER/in.vipgran" ] || { echo "missing $PEER/in.vipgran" >&2; exit 2; }

cargo build --release -q -p granclust --manifest-path "$ROOT/Cargo.toml"
GC="$CARGO_TARGET_DIR/release/granclust"

echo "load before granclust: $(cut -d' ' -f1-3 /proc/loadavg)"
GJ=$("$GC" bench --particles "$N" --periods "$PERIODS" --threads "$THREADS" \
      --amplitude-mm 5 --phase-pi "$THETA_PI" --json)
echo "granclust: $GJ"
read -r DT GRATE <<<"$(python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print(repr(d["dt"]), d["particle_steps_per_second"])' "$GJ")"

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cp "$PEER/in.vipgran" "$PEER/piston.stl" "$WORK/"
echo "load before LIGGGHTS: $(cut -d' ' -f1-3 /proc/loadavg)"
LAUNCH=(liggghts)
if [ "$THREADS" -gt 1 ]; then LAUNCH=(mpirun --allow-run-as-root --oversubscribe -np "$THREADS" liggghts); fi
( cd "$WORK" && "${LAUNCH[@]}" -in in.vipgran -var N "$N" -var A "$A" -var theta "PI*$THETA_PI" \
    -var dt "$DT" -var nper "$PERIODS" -var tag bench > log.txt 2>&1 ) || { tail -20 "$WORK/log.txt" >&2; exit 1; }
LOOP=$(grep "Loop time" "$WORK/log.txt" | tail -1)
echo "LIGGGHTS: $LOOP"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$LOOP" "$GRATE" "$N" <<'PY'
import re, sys
loop, grate, n = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", loop)
t, procs, steps, atoms = float(m[1]), int(m[2]), int(m[3]), int(m[4])
lrate = atoms * steps / t
print(f"LIGGGHTS: {atoms} atoms x {steps} steps / {t:.3f} s on {procs} procs = {lrate:.4e} particle-steps/s")
print(f"granclust: {grate:.4e} particle-steps/s")
print(f"ratio granclust / LIGGGHTS = {grate / lrate:.2f}")
PY
