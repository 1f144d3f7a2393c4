#!/usr/bin/env bash
# Ships what the dataset sweep has finished: collects data/vipgran-693.csv from the finished
# points of data/sweeps/vipgran-693, runs the study on it and installs its model bundle as
# data/models, the default of `granclust predict`. Rerun it whenever points have been added; the
# tests check that the CSV matches the point records and that the bundle was trained on the CSV.
#
#   scripts/ship-dataset.sh            (GRANCLUST = the binary to use, default target/release/granclust)
set -euo pipefail
cd "$(dirname "$0")/.."
GRANCLUST=${GRANCLUST:-target/release/granclust}
DIR=data/sweeps/vipgran-693
"$GRANCLUST" sweep collect --dir "$DIR" --out data/vipgran-693.csv
tmp=$(mktemp -d data/.ship.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
"$GRANCLUST" study --dataset data/vipgran-693.csv --out "$tmp" --quiet --no-report > /dev/null
rm -rf data/models.old
if [ -d data/models ]; then mv data/models data/models.old; fi
mv "$tmp/models" data/models
rm -rf data/models.old
echo "shipped: data/vipgran-693.csv and data/models ($(grep -c . data/vipgran-693.csv) lines with the header)"
