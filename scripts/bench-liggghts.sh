#!/usr/bin/env bash
# Side-by-side throughput of granclust and LIGGGHTS 3.8 on the VIP-Gran cell:
# same N, δt (granclust's auto δt), number of periods (both from a fresh insertion),
# A, θ and number of cores; prints wall times, particle-steps/s of each and the ratio.
#
#   scripts/bench-liggghts.sh [N=5643] [PERIODS=1] [THREADS=2]
#   scripts/bench-liggghts.sh --clustered [N=5643] [PERIODS=30] [THREADS=2]
#
# --clustered: the run from insertion in which the cluster forms and holds (A = 5 mm,
# θ = π). LIGGGHTS runs PERIODS − 1 periods and then the last one as a run of its own, so
# that its log times the last period (the clustered state) apart; granclust saves its state
# after the PERIODS periods (`bench --save-state`) and measures that state alone over one
# period (`bench --state`, contact histories relaxed, 200 untimed steps first). Both codes'
# totals over the PERIODS periods and their clustered-state rates are printed.
#
# Needs `liggghts` (apt-get install -y liggghts) and, for THREADS > 1, mpirun.
# The machine may be shared: the load average is printed before and after each run.
# On a shared machine run THREADS=1 as well: LIGGGHTS's MPI ranks poll while they wait for
# each other, and on this 2-core host with other jobs running its 2-rank run measured 3.7x
# slower than its 1-rank run (one period from insertion, 2026-12-22, load 6.6).
set -euo pipefail
CLUSTERED=0
if [ "${1:-}" = "--clustered" ]; then CLUSTERED=1; shift; fi
N=${1:-5643}
if [ "$CLUSTERED" = 1 ]; then PERIODS=${2:-30}; else PERIODS=${2:-1}; fi
THREADS=${3:-2}
A=0.005          # m
THETA_PI=1       # θ/π
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEER="$ROOT/peers/liggghts"
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
command -v liggghts >/dev/null || { echo "liggghts not found: apt-get install -y liggghts" >&2; exit 2; }
[ -f "$PEER/in.vipgran" ] || { echo "missing $PEER/in.vipgran" >&2; exit 2; }
if [ "$CLUSTERED" = 1 ] && ! python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) >= 2 else 1)" "$PERIODS"; then
  echo "--clustered needs PERIODS ≥ 2, not $PERIODS" >&2; exit 2
fi

cargo build --release -q -p granclust --manifest-path "$ROOT/Cargo.toml"
GC="$CARGO_TARGET_DIR/release/granclust"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "$(date -u +%FT%TZ) $(nproc) cores, git $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo n/a)"

echo "load before granclust: $(cut -d' ' -f1-3 /proc/loadavg)"
SAVE=()
if [ "$CLUSTERED" = 1 ]; then SAVE=(--save-state "$WORK/state.txt"); fi
GJ=$("$GC" bench --particles "$N" --periods "$PERIODS" --threads "$THREADS" \
      --amplitude-mm 5 --phase-pi "$THETA_PI" --json "${SAVE[@]}")
echo "granclust: $GJ"
GSJ=null
if [ "$CLUSTERED" = 1 ]; then
  echo "load before granclust (clustered state alone): $(cut -d' ' -f1-3 /proc/loadavg)"
  GSJ=$("$GC" bench --state "$WORK/state.txt" --periods 1 --threads "$THREADS" \
        --amplitude-mm 5 --phase-pi "$THETA_PI" --json)
  echo "granclust, clustered state: $GSJ"
fi
DT=$(python3 -c 'import json,sys; print(repr(json.loads(sys.argv[1])["dt"]))' "$GJ")

cp "$PEER/in.vipgran" "$PEER/piston.stl" "$WORK/"
echo "load before LIGGGHTS: $(cut -d' ' -f1-3 /proc/loadavg)"
LAUNCH=(liggghts)
if [ "$THREADS" -gt 1 ]; then LAUNCH=(mpirun --allow-run-as-root --oversubscribe -np "$THREADS" liggghts); fi
if [ "$CLUSTERED" = 1 ]; then
  PERVARS=(-var ntransper "$(python3 -c 'import sys; print(float(sys.argv[1]) - 1)' "$PERIODS")" -var nper 1)
else
  PERVARS=(-var nper "$PERIODS")
fi
( cd "$WORK" && "${LAUNCH[@]}" -in in.vipgran -var N "$N" -var A "$A" -var theta "PI*$THETA_PI" \
    -var dt "$DT" "${PERVARS[@]}" -var tag bench > log.txt 2>&1 ) || { tail -20 "$WORK/log.txt" >&2; exit 1; }
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
# The excitation runs: the last Loop time (default mode), or the last two (--clustered:
# the PERIODS − 1 periods, then the last one).
grep "Loop time" "$WORK/log.txt" | tail -n $((1 + CLUSTERED)) > "$WORK/loops.txt"
sed 's/^/LIGGGHTS: /' "$WORK/loops.txt"
python3 - "$WORK/loops.txt" "$GJ" "$GSJ" <<'PY'
import json, re, sys
loops = [re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", l)
         for l in open(sys.argv[1])]
g, gs = json.loads(sys.argv[2]), json.loads(sys.argv[3])
t = sum(float(m[1]) for m in loops)
steps = sum(int(m[3]) for m in loops)
atoms, procs = int(loops[-1][4]), int(loops[-1][2])
lrate = atoms * steps / t
grate = g["particle_steps_per_second"]
print(f"from insertion over {g['periods']} periods ({steps} steps, N = {atoms}, {procs} cores):")
print(f"  LIGGGHTS : {t:9.3f} s  {lrate:.4e} particle-steps/s")
print(f"  granclust: {g['wall_seconds']:9.3f} s  {grate:.4e} particle-steps/s ({g['steps']} steps)")
print(f"  ratio granclust / LIGGGHTS = {grate / lrate:.2f}")
if gs is not None:
    m = loops[-1]
    lc = int(m[4]) * int(m[3]) / float(m[1])
    gc = gs["particle_steps_per_second"]
    print(f"clustered state (one period: LIGGGHTS its last, granclust its saved state):")
    print(f"  LIGGGHTS : {float(m[1]):9.3f} s  {lc:.4e} particle-steps/s")
    print(f"  granclust: {gs['wall_seconds']:9.3f} s  {gc:.4e} particle-steps/s, {gs['contacts']} contacts")
    print(f"  ratio granclust / LIGGGHTS = {gc / lc:.2f}")
PY
