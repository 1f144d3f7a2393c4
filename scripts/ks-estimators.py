#!/usr/bin/env python3
"""The two estimators of each criterion on the shipped runs (docs/physics.md, "The two KS
estimators"): transitions at θ = π, cluster shares, seed-to-seed noise from the replicas, and the
frame-wise estimators' dependence on the number of analysed periods (frames = 60 per period).

Reads the committed point records of data/sweeps/vipgran-693 (their per-period series hold each
analysed period's extreme over its own frames) and prints markdown tables. No simulation.

    python3 scripts/ks-estimators.py [SWEEP_DIR]
"""
import glob
import json
import math
import os
import sys

KS_PHASES = (0.0, 0.25, 0.5, 0.75, 1.0)


def load(folder):
    runs = []
    for path in sorted(glob.glob(os.path.join(folder, "points", "*.json"))):
        point = json.load(open(path))
        r = point["record"]
        c = r["config"]
        runs.append({
            "index": point["index"],
            "key": (c["n_particles"], c["amplitude_mm"], c["phase_shift_pi"]),
            "delta_min": r["delta_min"],
            "phi_caged": r["phi_caged"],
            "series": r["series"],
        })
    return runs


def frame_ks(series, periods=None):
    v = [s["delta_min"] for s in series[:periods] if s["delta_min"] is not None]
    return min(v) if v else math.nan


def frame_caging(series, periods=None):
    v = [s["caged_max"] for s in series[:periods] if s["caged_max"] is not None]
    return max(v) if v else math.nan


def first_cluster(runs, value, below, amplitude):
    grid = sorted((r["key"][0], value(r)) for r in runs
                  if r["key"][1] == amplitude and r["key"][2] == 1.0)
    hit = [(n, v) for n, v in grid if (v < 0.0 if below else v > 0.05)]
    return hit[0] if hit else None


def pooled_sd(runs, value):
    groups = {}
    for r in runs:
        groups.setdefault(r["key"], []).append(value(r))
    ss, dof, points = 0.0, 0, 0
    for g in groups.values():
        if len(g) > 1:
            m = sum(g) / len(g)
            ss += sum((x - m) ** 2 for x in g)
            dof += len(g) - 1
            points += 1
    return math.sqrt(ss / dof), points


def split_states(runs, value, below):
    """Replicated points whose seeds disagree in state."""
    groups = {}
    for r in runs:
        groups.setdefault(r["key"], []).append(value(r))
    cluster = (lambda v: v < 0.0) if below else (lambda v: v > 0.05)
    reps = [g for g in groups.values() if len(g) > 1]
    return sum(len({cluster(v) for v in g}) > 1 for g in reps), len(reps)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "data/sweeps/vipgran-693"
    runs = load(folder)
    grid = [r for r in runs if r["index"] < 693]
    ks_grid = [r for r in grid if r["key"][2] in KS_PHASES]
    ks_all = [r for r in runs if r["key"][2] in KS_PHASES]
    estimators = [
        ("KS, phase-averaged (`delta_min`)", lambda r: r["delta_min"], True, ks_grid, ks_all),
        ("KS, frame-wise (`delta_min_frame`)", lambda r: frame_ks(r["series"]), True, ks_grid, ks_all),
        ("caging, phase-averaged (`phi_caged`)", lambda r: r["phi_caged"], False, grid, runs),
        ("caging, frame-wise (`phi_caged_frame`)", lambda r: frame_caging(r["series"]), False, grid, runs),
    ]
    print(f"{len(runs)} runs ({len(grid)} grid points, {len(runs) - len(grid)} replica runs) in {folder}\n")
    print("| estimator | first N with a cluster at θ = π, A = 2 mm | at A = 5 mm | cluster share (grid runs) "
          "| seed-to-seed SD (pooled, replicated points) | replicated points whose seeds disagree in state |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, value, below, rows, with_reps in estimators:
        cells = []
        for a in (2.0, 5.0):
            hit = first_cluster(rows, value, below, a)
            cells.append("none" if hit is None else f"{hit[0]} ({hit[1]:+.4f})")
        share = sum((value(r) < 0.0) if below else (value(r) > 0.05) for r in rows) / len(rows)
        sd, points = pooled_sd(with_reps, value)
        split, reps = split_states(with_reps, value, below)
        print(f"| {name} | {cells[0]} | {cells[1]} | {share:.3f} of {len(rows)} | {sd:.5f} ({points} points) "
              f"| {split} of {reps} |")
    print("\nThe reference study: A = 2 mm: N ≈ 3700; A = 5 mm: N = 1834 (Φ = 2.7 %).\n")
    print("Frame-wise estimators over the first n analysed periods (60 frames each; the caging periods "
          "are every 10th, so n periods hold ⌈n/10⌉ Voronoi periods):\n")
    print("| n periods | frames | KS frame-wise: mean over the 385 KS points | cluster share | SD (seeds) "
          "| first N at 2 mm | at 5 mm | caging frame-wise: cluster share of 693 | SD (seeds) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in (1, 2, 5, 10, 20, 30, 40, 60):
        ks = lambda r, n=n: frame_ks(r["series"], n)
        cg = lambda r, n=n: frame_caging(r["series"], n)
        mean = sum(ks(r) for r in ks_grid) / len(ks_grid)
        share = sum(ks(r) < 0 for r in ks_grid) / len(ks_grid)
        sd, _ = pooled_sd(ks_all, ks)
        f2 = first_cluster(ks_grid, ks, True, 2.0)
        f5 = first_cluster(ks_grid, ks, True, 5.0)
        cshare = sum(cg(r) > 0.05 for r in grid) / len(grid)
        csd, _ = pooled_sd(runs, cg)
        print(f"| {n} | {60 * n} | {mean:+.5f} | {share:.3f} | {sd:.5f} | {f2[0] if f2 else 'none'} "
              f"| {f5[0] if f5 else 'none'} | {cshare:.3f} | {csd:.5f} |")


if __name__ == "__main__":
    main()
