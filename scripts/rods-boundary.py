#!/usr/bin/env python3
"""Where the rods' boundary and the beads' cross the N axis at fixed A (θ = π), and the width of
the rod map's uncertain band there (docs/rods.md, "The first rod phase diagram").

Rods: the posterior mean of the explored map, on the nodes of its interactive page
(`granclust report --explore DIR … --out OUT` writes OUT/explorer.html), linear between nodes;
the band is where 0.05 < P(cluster) < 0.95 (the map's P(wrong) > 0.05). Beads: a dataset's runs
at θ = π on its own grid (replicas averaged), linear between its N nodes.

    python3 scripts/rods-boundary.py data/rods/report/explorer.html data/vipgran-693.csv
"""
import csv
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


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    html = open(sys.argv[1]).read()
    m = re.search(r'<script id="data" type="application/json">(.*?)</script>', html, re.S)
    d = json.loads(m.group(1))
    n, a = d["n"], d["a"]
    beads = list(csv.DictReader(open(sys.argv[2])))
    bn = sorted({int(r["n_particles"]) for r in beads})
    column = {"ks": "delta_min", "caging": "phi_caged"}
    print("| criterion | A (mm) | rods N* | rods band (N) | beads N* |")
    print("| --- | --- | --- | --- | --- |")
    for c in d["criteria"]:
        models = {m["id"]: m["values"] for m in c["models"]}
        mean, p = models["gp_mean"], models["gp_p_cluster"]
        for target in [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]:
            j = min(range(len(a)), key=lambda j: abs(a[j] - target))
            row = lambda v: [v[j * len(n) + i] for i in range(len(n))]
            rc = crossing(n, row(mean), c["threshold"])
            band = [n[i] for i, q in enumerate(row(p)) if 0.05 < q < 0.95]
            width = f"{min(band):.0f}–{max(band):.0f}" if band else "—"
            bv = []
            for N in bn:
                rs = [
                    float(r[column[c["id"]]])
                    for r in beads
                    if int(r["n_particles"]) == N
                    and abs(float(r["amplitude_mm"]) - a[j]) < 1e-9
                    and float(r["phase_shift_pi"]) == 1.0
                    and r[column[c["id"]]]
                ]
                bv.append(sum(rs) / len(rs) if rs else float("nan"))
            bc = crossing(bn, bv, c["threshold"])
            fmt = lambda v: "—" if v is None else f"{v:.0f}"
            print(f"| {c['id']} | {a[j]:.2f} | {fmt(rc)} | {width} | {fmt(bc)} |")


if __name__ == "__main__":
    main()
