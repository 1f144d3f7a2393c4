#!/usr/bin/env python3
"""Two threads against one, from a log of scripts/bench-scaling.sh.

This host's cores change speed from second to second (by up to 1.6x, with its neighbours'
load; docs/benchmarks.md), so one round's ratio says little. Over many rounds the fastest
ones are those the host disturbed least: the headline is the ratio of the 10 % quantiles
(the fastest tenth of each column), with the fastest round and the median beside it. The
rule is fixed here, before any sitting.

    python3 scripts/bench-scaling.py LOG
"""
import json
import re
import statistics
import sys


def quantile(v, q):
    v = sorted(v)
    k = (len(v) - 1) * q
    lo = int(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


walls = {}
for line in open(sys.argv[1]):
    m = re.match(r"round (\d+) t=(\d) (\S+) (\{.*\})$", line.strip())
    if m:
        walls.setdefault(m.group(3), {}).setdefault(int(m.group(2)), []).append(
            json.loads(m.group(4))["wall_seconds"])
if not walls:
    sys.exit("no rounds in the log")
stats = {}
print("| build | threads | rounds | fastest (s) | 10 % quantile (s) | median (s) |")
print("| --- | --- | --- | --- | --- | --- |")
for b, by_t in walls.items():
    for t, v in sorted(by_t.items()):
        s = (min(v), quantile(v, 0.1), statistics.median(v))
        stats[(b, t)] = s
        print(f"| {b} | {t} | {len(v)} | {s[0]:.3f} | {s[1]:.3f} | {s[2]:.3f} |")
print()
print("| build | 2 threads over 1: fastest | 10 % quantile | median |")
print("| --- | --- | --- | --- |")
for b in walls:
    if (b, 1) in stats and (b, 2) in stats:
        r = [stats[(b, 1)][k] / stats[(b, 2)][k] for k in range(3)]
        print(f"| {b} | {r[0]:.3f}x | {r[1]:.3f}x | {r[2]:.3f}x |")
builds = list(walls)
if len(builds) >= 2:
    old, new = builds[0], builds[-1]
    print()
    print(f"| threads | {old} over {new}: fastest | 10 % quantile | median |")
    print("| --- | --- | --- | --- |")
    for t in (1, 2):
        if (old, t) in stats and (new, t) in stats:
            r = [stats[(old, t)][k] / stats[(new, t)][k] for k in range(3)]
            print(f"| {t} | {r[0]:.3f}x | {r[1]:.3f}x | {r[2]:.3f}x |")
