#!/usr/bin/env python3
"""The θ scan of rods beside the beads at the same (N, A): a markdown table of δmin and φcaged
against θ/π for the rods' runs (a `sweep collect` CSV with an `aspect_ratio` column) and for the
beads of a sphere dataset (mean over its runs at each θ), and the span of each over θ.

    python3 scripts/rods-theta.py data/rods/theta-scan.csv data/vipgran-693.csv
"""
import csv
import sys
from collections import defaultdict


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_theta(rs, n, a):
    out = defaultdict(list)
    for r in rs:
        if int(r["n_particles"]) == n and abs(float(r["amplitude_mm"]) - a) < 1e-9:
            out[float(r["phase_shift_pi"])].append(r)
    return out


def mean(rs, key):
    v = [float(r[key]) for r in rs if r.get(key)]
    return sum(v) / len(v) if v else float("nan")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rods, beads = rows(sys.argv[1]), rows(sys.argv[2])
    if not rods or "aspect_ratio" not in rods[0]:
        sys.exit(f"{sys.argv[1]}: not a rod dataset (no aspect_ratio column)")
    n, a = int(rods[0]["n_particles"]), float(rods[0]["amplitude_mm"])
    l = rods[0]["aspect_ratio"]
    r_t, b_t = by_theta(rods, n, a), by_theta(beads, n, a)
    print(f"N = {n} (the beads' fill fraction; rods of ℓ = {l}), A = {a} mm\n")
    print("| θ/π | rods δmin | rods φcaged | rods state KS / caging | beads δmin | beads φcaged | beads state KS / caging |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    span = defaultdict(list)
    for t in sorted(r_t):
        rd, rc = mean(r_t[t], "delta_min"), mean(r_t[t], "phi_caged")
        bd, bc = mean(b_t.get(t, []), "delta_min"), mean(b_t.get(t, []), "phi_caged")
        for k, v in [("rods δmin", rd), ("rods φcaged", rc), ("beads δmin", bd), ("beads φcaged", bc)]:
            if v == v:
                span[k].append(v)
        state = lambda d, c: f"{'cluster' if d < 0 else 'gas'} / {'cluster' if c > 0.05 else 'gas'}" if d == d else "—"
        nb, nr = len(b_t.get(t, [])), len(r_t[t])
        runs = lambda k: f" ({k} runs)" if k > 1 else ""
        print(f"| {t:g} | {rd:+.4f} | {rc:.4f} | {state(rd, rc)}{runs(nr)} | {bd:+.4f} | {bc:.4f} | {state(bd, bc)}{runs(nb)} |")
    print()
    for k, v in span.items():
        print(f"- span over θ of {k}: {max(v) - min(v):.4f} (from {min(v):+.4f} to {max(v):+.4f})")
    # Seed-to-seed SD where a θ has several runs (sample SD, pooled over those θ).
    for name, rs in [("rods", r_t), ("beads", b_t)]:
        for key in ["delta_min", "phi_caged"]:
            var, dof = 0.0, 0
            for runs_at in rs.values():
                v = [float(r[key]) for r in runs_at if r.get(key)]
                if len(v) > 1:
                    m = sum(v) / len(v)
                    var += sum((x - m) ** 2 for x in v)
                    dof += len(v) - 1
            if dof:
                print(f"- seed-to-seed SD of the {name}' {key}: {(var / dof) ** 0.5:.4f} ({dof} degrees of freedom)")


if __name__ == "__main__":
    main()
