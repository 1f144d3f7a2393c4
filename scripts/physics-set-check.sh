#!/usr/bin/env bash
# `granclust simulate --set KEY=VALUE` against the one-point grid of the same physics: plans and
# runs configs/checks/set-shear-modulus.toml (N = 3738, A = 2 mm, θ = π, 60 + 60 periods,
# G = 1.923 MPa), runs `simulate --set material.shear_modulus=1.923e6` on the same point and
# seed beside it (one thread each), and compares the two records field by field but the cost.
# About 3 minutes on two idle cores. Exit 1 if a field differs.
#
#   scripts/physics-set-check.sh [WORKDIR]      (GRANCLUST = the binary, default target/release/granclust)
set -euo pipefail
cd "$(dirname "$0")/.."
GRANCLUST=$(realpath "${GRANCLUST:-target/release/granclust}")
grid=$(realpath configs/checks/set-shear-modulus.toml)
work=${1:-$(mktemp -d /tmp/granclust-set-check.XXXXXX)}
mkdir -p "$work"
cd "$work"
rm -rf sweep
"$GRANCLUST" sweep plan --grid "$grid" --dir sweep > /dev/null
seed=$(python3 -c 'import json; print(json.load(open("sweep/plan.json"))["points"][0]["config"]["seed"])')
"$GRANCLUST" sweep run --dir sweep --jobs 1 --threads 1 --no-progress > sweep.log 2>&1 &
"$GRANCLUST" simulate --particles 3738 --amplitude-mm 2 --phase-pi 1 --seed "$seed" --threads 1 \
    --quiet --set material.shear_modulus=1.923e6 --out simulate.json > simulate.log 2>&1
wait
python3 - <<'P'
import json, sys
grid = json.load(open("sweep/points/00000.json"))["record"]
run = json.load(open("simulate.json"))
cost = {"wall_seconds", "criteria_seconds", "particle_steps_per_second", "threads", "host_cpu_percent"}
fields = sorted((set(grid) | set(run)) - cost)
differ = [k for k in fields if grid.get(k) != run.get(k)]
print(f"{len(fields)} fields compared, {len(differ)} differ {differ}; "
      f"δmin {run['delta_min']}, φcaged {run['phi_caged']}; "
      f"wall {grid['wall_seconds']:.1f} s (grid) and {run['wall_seconds']:.1f} s (simulate)")
sys.exit(1 if differ else 0)
P
