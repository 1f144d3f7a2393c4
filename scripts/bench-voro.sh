#!/usr/bin/env bash
# The caging criterion of one frame against voro++'s computation of the same cells, rounds
# interleaved (docs/benchmarks.md, "Criteria"): peers/voro/voro_timing.cc (the container built
# and every cell computed, the file read once, untimed) beside granclust's
# `voronoi_timing --caging FILE` (the criterion on 1 and 2 threads, the fastest of 7).
#
#   scripts/bench-voro.sh FRAME [FRAME…]      (FRAME: id x y z in mm, the voro++ input)
#
# scripts/bench-engine-pair.sh writes such frames (WORK/frame_cluster.txt, frame_gas.txt).
# Needs g++ and Debian's voro++-dev (apt-get install -y g++ voro++-dev).
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 FRAME [FRAME…]" >&2; exit 2; }
[ -f /usr/include/voro++/voro++.hh ] || { echo "voro++ headers not found: apt-get install -y voro++-dev" >&2; exit 2; }
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$(mktemp -d)
g++ -O2 -o "$BIN/voro_timing" "$ROOT/peers/voro/voro_timing.cc" -I/usr/include/voro++ -lvoro++
cargo build --release -q -p granclust-analysis --example voronoi_timing --manifest-path "$ROOT/Cargo.toml"
VT="${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/voronoi_timing"
echo "# start $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in 1 2 3; do
  for f in "$@"; do
    echo "round $r $(basename "$f") $("$BIN/voro_timing" "$f" -20 20 -15 15 -15 15 9)"
    "$VT" --caging "$f" | grep -E "prefiltered|cells built" | sed "s/^/round $r $(basename "$f") /"
  done
done
echo "# end $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
