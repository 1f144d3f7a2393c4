#!/usr/bin/env bash
# Two builds of granclust side by side in one sitting, the engine benchmarks of
# docs/benchmarks.md (2026-12-25): OLD and NEW are two `granclust` binaries (e.g. a build of
# an earlier commit and target/release/granclust). Prints one line per measurement to stdout;
# `python3 scripts/bench-engine-pair.py LOG` makes the tables.
#
#   scripts/bench-engine-pair.sh OLD NEW [WORK=a fresh temporary folder]
#
#   a. the clustered state (the state after 30 periods at N = 5643, A = 5 mm, θ = π, saved by
#      OLD), `bench --state STATE --periods 1`, five rounds alternating, 1 and 2 threads;
#   b. `scripts/bench-liggghts.sh --clustered 5643 30 1` and `… 30 2` (LIGGGHTS 3.8 against the
#      repository's build), each followed by both builds over the same 30 periods;
#   c. one period from insertion at N = 1834 … 18000, two rounds, 1 and 2 threads;
#   e. the caging criterion of one frame (the clustered state, and the gas after 1 period)
#      against voro++ on the same points (`voronoi_timing --caging`, the repository's build;
#      voro++'s command line, and its computation alone by scripts/bench-voro.sh where
#      Debian's voro++-dev is installed);
#   d. one full run at (5643, 5 mm, π) on 2 threads by each build.
# Needs liggghts, mpirun and voro++ (apt-get install -y liggghts openmpi-bin voro++). Run it on
# an otherwise idle machine: the host's load is printed at the start and the end.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD NEW [WORK]" >&2; exit 2; }
OLD=$(readlink -f "$1"); NEW=$(readlink -f "$2")
for b in "$OLD" "$NEW"; do [ -x "$b" ] || { echo "not an executable: $b" >&2; exit 2; }; done
for t in liggghts mpirun voro++; do
  command -v $t >/dev/null || { echo "$t not found: apt-get install -y liggghts openmpi-bin voro++" >&2; exit 2; }
done
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${3:-$(mktemp -d)}
mkdir -p "$WORK"
cargo build --release -q -p granclust-analysis --example voronoi_timing --manifest-path "$ROOT/Cargo.toml"
VT="${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/voronoi_timing"
echo "# start $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg) old $("$OLD" --version) new $("$NEW" --version)"
"$OLD" bench --particles 5643 --periods 30 --threads 2 --amplitude-mm 5 --phase-pi 1 --json \
  --save-state "$WORK/cluster.txt" > /dev/null
"$OLD" bench --particles 5643 --periods 1 --threads 2 --amplitude-mm 5 --phase-pi 1 --json \
  --save-state "$WORK/gas.txt" > /dev/null
echo "## a. clustered state, bench --state, 5 rounds alternating"
for r in 1 2 3 4 5; do for t in 1 2; do for b in old new; do
  B=$OLD; [ $b = new ] && B=$NEW
  echo "a $b t=$t $("$B" bench --state "$WORK/cluster.txt" --periods 1 --threads $t --amplitude-mm 5 --phase-pi 1 --json)"
done; done; done
echo "## b. LIGGGHTS side by side"
for t in 1 2; do
  echo "b liggghts t=$t"; "$ROOT/scripts/bench-liggghts.sh" --clustered 5643 30 $t 2>&1
  for b in old new; do
    B=$OLD; [ $b = new ] && B=$NEW
    echo "b $b t=$t $("$B" bench --particles 5643 --periods 30 --threads $t --amplitude-mm 5 --phase-pi 1 --json)"
  done
done
echo "## c. N scaling, 1 period from insertion"
for r in 1 2; do for n in 1834 3738 5643 9000 18000; do for t in 1 2; do for b in old new; do
  B=$OLD; [ $b = new ] && B=$NEW
  echo "c $b t=$t $("$B" bench --particles $n --periods 1 --threads $t --amplitude-mm 5 --phase-pi 1 --json)"
done; done; done; done
echo "## e. caging of one frame against voro++"
for f in cluster gas; do
  # The voro++ input: id x y z in mm.
  awk 'NR > 2 && NF { printf "%d %.17g %.17g %.17g\n", NR - 3, $1 * 1e3, $2 * 1e3, $3 * 1e3 }' \
    "$WORK/$f.txt" > "$WORK/frame_$f.txt"
  echo "e $f"; "$VT" --caging "$WORK/frame_$f.txt" | sed "s/^/e $f /"
  for i in 1 2 3; do
    /usr/bin/time -f "e voro++ $f %e s wall %U s user" voro++ -c "%i %v" -20 20 -15 15 -15 15 "$WORK/frame_$f.txt" 2>&1
  done
done
# voro++'s computation alone (its library, peers/voro), where its headers are installed.
if [ -f /usr/include/voro++/voro++.hh ]; then
  "$ROOT/scripts/bench-voro.sh" "$WORK/frame_cluster.txt" "$WORK/frame_gas.txt" | sed "s/^/e /"
fi
echo "## d. full reference run, 2 threads"
for b in new old; do
  B=$OLD; [ $b = new ] && B=$NEW
  /usr/bin/time -f "d $b %e s wall %U s user %S s sys" "$B" simulate --particles 5643 \
    --amplitude-mm 5 --phase-pi 1 --threads 2 --quiet --out "$WORK/full-$b.json" 2>&1 | grep '^d '
done
echo "# end $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg) work $WORK"
