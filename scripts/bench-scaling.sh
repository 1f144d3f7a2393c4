#!/usr/bin/env bash
# Two threads against one on the clustered state, many short rounds (docs/benchmarks.md,
# "Two threads against one, 40 rounds"): ROUNDS rounds of `bench --state STATE --periods 1`,
# each round 1 thread then 2 threads by every build given, one JSON line per measurement.
# `python3 scripts/bench-scaling.py LOG` makes the table.
#
#   scripts/bench-scaling.sh STATE ROUNDS GRANCLUST [GRANCLUST…] > LOG
#
# STATE: a bead state, e.g. the clustered one that `bench --particles 5643 --periods 30
# --save-state STATE` writes. Run it on an otherwise idle machine.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 STATE ROUNDS GRANCLUST [GRANCLUST…]" >&2; exit 2; }
STATE=$1; ROUNDS=$2; shift 2
[ -f "$STATE" ] || { echo "no state file: $STATE" >&2; exit 2; }
for b in "$@"; do [ -x "$b" ] || { echo "not an executable: $b" >&2; exit 2; }; done
echo "# start $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
for b in "$@"; do echo "# build $("$b" --version)"; done
for r in $(seq 1 "$ROUNDS"); do
  for t in 1 2; do
    for b in "$@"; do
      echo "round $r t=$t $(basename "$b"):$("$b" --version | cut -d' ' -f2) $("$b" bench --state "$STATE" --periods 1 --threads $t --json)"
    done
  done
done
echo "# end $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
