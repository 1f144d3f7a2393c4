#!/usr/bin/env bash
# Reruns shipped dataset points with Voronoi caging on every analysed frame (the shipped runs
# compute it on every 10th analysed period), same seed, protocol and physics, so that the
# trajectory is the shipped one (its δmin must come out equal to the record's) and only the
# caging sampling differs. One record per point in OUT (written atomically by `simulate --out`);
# a point whose record exists is skipped, so a killed run resumes where it stopped.
#
#   scripts/caging-every-frame.sh OUT INDEX...     (INDEX = plan index in data/sweeps/vipgran-693)
#
# GRANCLUST = the binary to use (default target/release/granclust). One run at a time, 1 thread.
set -euo pipefail
cd "$(dirname "$0")/.."
GRANCLUST=${GRANCLUST:-target/release/granclust}
out=${1:?usage: scripts/caging-every-frame.sh OUT INDEX...}
shift
mkdir -p "$out"
for index in "$@"; do
    file=$(printf 'data/sweeps/vipgran-693/points/%05d.json' "$index")
    target=$(printf '%s/%05d.json' "$out" "$index")
    [ -e "$target" ] && continue
    read -r n a p seed overlap < <(python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))["record"]["config"]
print(c["n_particles"], c["amplitude_mm"], c["phase_shift_pi"], c["seed"], c["max_overlap_fraction"])' "$file")
    "$GRANCLUST" simulate --particles "$n" --amplitude-mm "$a" --phase-pi "$p" --seed "$seed" \
        --max-overlap "$overlap" --caging-every 1 --threads 1 --quiet --out "$target"
    echo "$index done ($n, $a mm, $p π)"
done
