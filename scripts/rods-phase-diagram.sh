#!/usr/bin/env bash
# The first rod phase diagram (data/rods/README.md, docs/rods.md "The first rod phase diagram"):
# rods of ℓ = 5 in the VIP-Gran cell, the (N, A) plane at θ = π explored with both criteria,
# 6 check points, the θ scan at (3357, 3.5 mm), the study of the rod runs and the figure of the
# rod boundary beside the beads'. Resumable: every step skips what is done.
#
#   bash scripts/rods-phase-diagram.sh [JOBS]      (default 2 jobs of one thread)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${1:-2}
bin=${GRANCLUST:-granclust}
"$bin" explore --spec configs/rods/l5-theta-pi.toml --dir data/rods/explore-l5 \
    --jobs "$jobs" --threads "$jobs" --no-progress --check 6
"$bin" sweep collect --dir data/rods/explore-l5 --out data/rods/explore-l5.csv
"$bin" sweep collect --dir data/rods/explore-l5/check --out data/rods/explore-l5-check.csv
[ -f data/rods/theta-scan/plan.json ] ||
    "$bin" sweep plan --grid configs/rods/l5-theta-scan.toml --dir data/rods/theta-scan
"$bin" sweep run --dir data/rods/theta-scan --jobs "$jobs" --threads "$jobs" --no-progress
"$bin" sweep collect --dir data/rods/theta-scan --out data/rods/theta-scan.csv
python3 scripts/rods-theta.py data/rods/theta-scan.csv data/vipgran-693.csv
# The map with the beads' measured boundary at θ = π beside it (the figure of docs/rods.md).
"$bin" report --explore data/rods/explore-l5 --dataset data/vipgran-693.csv --out data/rods/report
# Every rod run of ℓ = 5 (explored, checked, θ scan) as one dataset, studied like the beads'.
{
    cat data/rods/explore-l5.csv
    tail -n +2 data/rods/explore-l5-check.csv
    tail -n +2 data/rods/theta-scan.csv
} > data/rods/l5-runs.csv
"$bin" study --dataset data/rods/l5-runs.csv --out data/rods/study --quiet
"$bin" predict --models data/rods/study --aspect-ratio 5 --particles 3738 --amplitude-mm 3 --phase-pi 1
