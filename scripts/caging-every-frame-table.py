#!/usr/bin/env python3
"""Compares the every-frame caging reruns (scripts/caging-every-frame.sh) with the shipped runs
of the same points and seeds: the trajectory must be the shipped one (δmin equal to the last
bit), and then φcaged on every frame against φcaged on every 10th analysed period, their states,
and the frame-wise maxima. Prints a markdown table and a summary.

    python3 scripts/caging-every-frame-table.py [RERUN_DIR] [SWEEP_DIR]
"""
import glob
import json
import os
import sys

THRESHOLD = 0.05


def main():
    reruns = sys.argv[1] if len(sys.argv) > 1 else "data/caging-every-frame"
    sweep = sys.argv[2] if len(sys.argv) > 2 else "data/sweeps/vipgran-693"
    rows, shifts, flips, same_traj = [], [], 0, 0
    share_new, share_old, margins = [], [], []
    flipped_margins = []
    cost_new = cost_old = 0.0
    for path in sorted(glob.glob(os.path.join(reruns, "*.json"))):
        new = json.load(open(path))
        index = int(os.path.basename(path)[:-5])
        old = json.load(open(os.path.join(sweep, "points", f"{index:05d}.json")))["record"]
        c = new["config"]
        same = new["delta_min"] == old["delta_min"] and new["seed"] == old["seed"]
        same_traj += same
        every10 = old["phi_caged"]
        every = new["phi_caged"]
        # The frame-wise maximum over the shipped run's Voronoi frames (every 10th period).
        fw10 = max(s["caged_max"] for s in old["series"] if s["caged_max"] is not None)
        fw = new["phi_caged_frame"]
        flip = (every10 > THRESHOLD) != (every > THRESHOLD)
        flips += flip
        if flip:
            flipped_margins.append(abs(every10 - THRESHOLD))
        shifts.append(every - every10)
        cost_new += new["wall_seconds"]
        cost_old += old["wall_seconds"]
        share_new.append(new["criteria_seconds"] / new["wall_seconds"])
        share_old.append(old["criteria_seconds"] / old["wall_seconds"])
        margins.append(abs(every10 - THRESHOLD))
        rows.append(f"| {index} | {c['n_particles']} | {c['amplitude_mm']} | {c['phase_shift_pi']} "
                    f"| {'yes' if same else '**no**'} | {every10:.4f} | {every:.4f} | {every - every10:+.4f} "
                    f"| {'**flips**' if flip else 'same'} | {fw10:.4f} | {fw:.4f} |")
    if not rows:
        print(f"no reruns in {reruns}")
        return
    print("| plan index | N | A (mm) | θ/π | same trajectory (δmin equal) | φcaged, every 10th period "
          "(shipped) | φcaged, every frame | shift | caging state | frame-wise max, every 10th "
          "| frame-wise max, every frame |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(rows))
    n = len(shifts)
    mean = sum(shifts) / n
    sd = (sum((s - mean) ** 2 for s in shifts) / (n - 1)) ** 0.5 if n > 1 else float("nan")
    print(f"\n{n} points, {same_traj} on the shipped trajectory; φcaged every frame − every 10th "
          f"period: mean {mean:+.4f}, SD {sd:.4f}, min {min(shifts):+.4f}, max {max(shifts):+.4f}; "
          f"caging states flipped: {flips} of {n}; wall time {cost_new / 3600:.2f} h against "
          f"{cost_old / 3600:.2f} h for the shipped runs (different host loads).")
    se = sd / n ** 0.5 if n > 1 else float("nan")
    print(f"Standard error of the mean shift {se:.4f} (mean/SE = {mean / se:+.2f}); the criteria take "
          f"{100 * sum(share_new) / n:.0f} % of a run's wall time with every frame against "
          f"{100 * sum(share_old) / n:.0f} % with every 10th period; shipped φcaged within "
          f"{max(margins):.4f} of the threshold at these points, the flipped ones within "
          f"{max(flipped_margins, default=0.0):.4f}.")


if __name__ == "__main__":
    main()
