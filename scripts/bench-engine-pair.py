#!/usr/bin/env python3
"""The tables of one sitting of scripts/bench-engine-pair.sh: python3 scripts/bench-engine-pair.py LOG

Per section of the log: (a) the clustered state's wall time per round for both builds, the
ratio per round and its median, the list builds, and the second thread's gain per round;
(b) LIGGGHTS' and granclust's totals as bench-liggghts.sh printed them, then both builds over
the same 30 periods; (c) particle-steps/s per N, build and thread count (median of the
rounds); (e) the caging times and voro++'s; (d) the full runs' wall times.
"""
import collections
import json
import re
import statistics as st
import sys


def main(path):
    a = collections.defaultdict(list)
    c = collections.defaultdict(list)
    b, other = [], []
    for line in open(path):
        m = re.match(r"([abc]) (old|new) t=(\d) (\{.*\})", line)
        if m:
            j = json.loads(m.group(4))
            row = (j["wall_seconds"], j["particle_steps_per_second"], j["rebuilds"])
            key = (m.group(2), int(m.group(3)))
            if m.group(1) == "a":
                a[key].append(row)
            elif m.group(1) == "c":
                c[key + (j["n_particles"],)].append(row)
            else:
                b.append(key + row)
        elif re.match(r"(  LIGGGHTS|  granclust|  ratio|from insertion|clustered state|e |d )", line):
            other.append(line.rstrip())
    print("a. the clustered state, 12060 steps: wall seconds per round")
    for t in (1, 2):
        old, new = [r[0] for r in a[("old", t)]], [r[0] for r in a[("new", t)]]
        ratios = [o / n for o, n in zip(old, new)]
        if not ratios:
            continue
        print(f"  {t} thread(s): old {' '.join(f'{x:.3f}' for x in old)}; new {' '.join(f'{x:.3f}' for x in new)}")
        print(f"    old/new {' '.join(f'{x:.2f}' for x in ratios)}, median {st.median(ratios):.2f}; "
              f"list builds {a[('old', t)][0][2]} (old) {a[('new', t)][0][2]} (new)")
    for name in ("old", "new"):
        g = [x[0] / y[0] for x, y in zip(a[(name, 1)], a[(name, 2)])]
        if g:
            print(f"  2 threads over 1, {name}: {' '.join(f'{x:.2f}' for x in g)}, median {st.median(g):.2f}")
    print("b. LIGGGHTS and both builds over 30 periods from insertion")
    for line in other:
        if not line.startswith(("e ", "d ")):
            print("  " + line.strip())
    for name, t, wall, rate, builds in b:
        print(f"  {name} {t} thread(s): {wall:.2f} s, {rate:.3e} particle-steps/s, {builds} list builds")
    print("c. one period from insertion: particle-steps/s (median of the rounds), list builds")
    for n in sorted({k[2] for k in c}):
        cells = []
        for t in (1, 2):
            for name in ("old", "new"):
                v = c[(name, t, n)]
                if v:
                    cells.append(f"{name} {t}t {st.median(r[1] for r in v):.3e} ({v[0][2]})")
        print(f"  N = {n}: " + "; ".join(cells))
    print("e, d. caging against voro++; the full runs")
    for line in other:
        if line.startswith(("e ", "d ")):
            print("  " + line)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: bench-engine-pair.py LOG")
    main(sys.argv[1])
