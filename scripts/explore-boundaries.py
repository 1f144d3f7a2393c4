#!/usr/bin/env python3
"""Two explored maps of the same (N, A) slice side by side: where each map's boundary crosses the
N axis at fixed A, each map's uncertain band there (0.05 < P(cluster) < 0.95, the map's
P(wrong) > 0.05), and whether each boundary lies inside the other map's band.

The maps are read from the explorer pages that `granclust report --explore DIR --out OUT` writes
(OUT/explorer.html): the posterior mean on the page's nodes, linear between nodes.

    python3 scripts/explore-boundaries.py data/explore/report/explorer.html \\
        data/explore/slice-30hz-decided/report/explorer.html
"""
import json
import re
import sys


def crossing(xs, vals, thr):
    for i in range(len(xs) - 1):
        v0, v1 = vals[i] - thr, vals[i + 1] - thr
        if v0 == 0:
            return xs[i]
        if v0 * v1 < 0:
            return xs[i] + (xs[i + 1] - xs[i]) * v0 / (v0 - v1)
    return None


def page(path):
    html = open(path).read()
    m = re.search(r'<script id="data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def boundary(d, criterion, target):
    n, a = d["n"], d["a"]
    c = next(c for c in d["criteria"] if c["id"] == criterion)
    models = {m["id"]: m["values"] for m in c["models"]}
    mean, p = models["gp_mean"], models["gp_p_cluster"]
    j = min(range(len(a)), key=lambda j: abs(a[j] - target))
    row = lambda v: [v[j * len(n) + i] for i in range(len(n))]
    # The band's edges: where P(cluster) crosses 0.05 and 0.95, linear between nodes (a box
    # end where the band reaches it).
    q = row(p)
    inner = [i for i, v in enumerate(q) if 0.05 < v < 0.95]
    edges = [x for x in (crossing(n, q, 0.05), crossing(n, q, 0.95)) if x is not None]
    if inner:
        edges += [n[min(inner)], n[max(inner)]]
        if min(inner) == 0:
            edges.append(n[0])
        if max(inner) == len(n) - 1:
            edges.append(n[-1])
    band = (min(edges), max(edges)) if edges else None
    return crossing(n, row(mean), c["threshold"]), band


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    first, second = page(sys.argv[1]), page(sys.argv[2])
    fmt = lambda v: "—" if v is None else f"{v:.0f}"
    band = lambda b: "—" if b is None else f"{b[0]:.0f}–{b[1]:.0f}"
    inside = lambda x, b: "—" if x is None or b is None else ("yes" if b[0] <= x <= b[1] else "no")
    print("| criterion | A (mm) | first N* | first band | second N* | second band | second N* in first band | first N* in second band |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for c in [c["id"] for c in first["criteria"]]:
        for target in [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]:
            x1, b1 = boundary(first, c, target)
            x2, b2 = boundary(second, c, target)
            print(
                f"| {c} | {target:.1f} | {fmt(x1)} | {band(b1)} | {fmt(x2)} | {band(b2)} | "
                f"{inside(x2, b1)} | {inside(x1, b2)} |"
            )


if __name__ == "__main__":
    main()
