#!/usr/bin/env bash
# Runs (or resumes) the shipped dataset's sweep, data/sweeps/vipgran-693, on this machine:
# JOBS single-thread runs at once, in an order whose every prefix covers the grid:
#   1. the 385-point KS subset (θ/π ∈ {0, 0.25, 0.5, 0.75, 1}) in a golden-ratio order
#      (position k sorted by frac(k·0.618…)), so that a partial sweep spreads over N, A, θ;
#   2. the 54 replica runs (plan indices 693..746), the dataset's own noise floor;
#   3. the other 308 points (θ/π = 0.125, 0.375, 0.625, 0.875) in the same kind of order.
# Finished points are skipped, a killed run loses only the points in progress, so rerunning
# this script resumes. Collect with:
#   granclust sweep collect --dir data/sweeps/vipgran-693 --out data/vipgran-693.csv
#
#   scripts/run-dataset.sh [JOBS]        (default 2; GRANCLUST = the binary to use)
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${1:-2}
GRANCLUST=${GRANCLUST:-target/release/granclust}
DIR=data/sweeps/vipgran-693
[ -f "$DIR/plan.json" ] || "$GRANCLUST" sweep plan --grid configs/vipgran-693.toml --dir "$DIR"

spread() { # COUNT: 0..COUNT-1 in golden-ratio order
  awk -v n="$1" 'BEGIN { for (k = 0; k < n; k++) { f = k * 0.6180339887498949; printf "%.12f %d\n", f - int(f), k } }' |
    sort -n | awk '{ print $2 }'
}
{
  spread 385 | awk '{ print 9 * int($1 / 5) + 2 * ($1 % 5) }'   # θ index 0, 2, 4, 6, 8
  seq 693 746
  spread 308 | awk '{ print 9 * int($1 / 4) + 2 * ($1 % 4) + 1 }' # θ index 1, 3, 5, 7
} | xargs -P "$JOBS" -I{} "$GRANCLUST" sweep run --dir "$DIR" --index {} --threads 1 --no-progress || true
"$GRANCLUST" sweep status --dir "$DIR"
