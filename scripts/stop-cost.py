#!/usr/bin/env python3
"""The cost of `stop = "decided"` against the full protocol in one sitting (scripts/stop-cost-plan.py):
per pair of runs of one seed, the core-seconds of each, and whether the decided run's criteria are
the full run's (bit for bit where it fell back to the full protocol).

    python3 scripts/stop-cost.py data/stop-cost
"""
import json
import os
import sys


def main(folder):
    plan = json.load(open(os.path.join(folder, "plan.json")))
    runs = {}
    for p in plan["points"]:
        f = os.path.join(folder, "points", f"{p['index']:05}.json")
        if os.path.exists(f):
            r = json.load(open(f))["record"]
            runs.setdefault(r["seed"], {})[r["config"].get("stop", "full")] = r
    print("| N | A (mm) | θ/π | decided run | periods | core-s decided | core-s full | share | δmin, φcaged equal |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    tot_d = tot_f = 0.0
    groups = {}
    for seed, pair in runs.items():
        if set(pair) != {"decided", "full"}:
            continue
        d, f = pair["decided"], pair["full"]
        sd = d["stop_decision"]
        kind = "fell back" if sd.get("full_window") else ("decided" if d.get("stopped_after") else "ran its length")
        t = sd["transient"]["periods"] if sd.get("transient") and not sd.get("full_window") else d["config"]["transient"]
        a = d.get("stopped_after") or (d["config"]["periods"] - d["config"]["transient"])
        cd, cf = d["wall_seconds"] * d["threads"], f["wall_seconds"] * f["threads"]
        tot_d += cd
        tot_f += cf
        g = groups.setdefault(kind, [0.0, 0.0, 0])
        g[0] += cd
        g[1] += cf
        g[2] += 1
        equal = (d["delta_min"], d["phi_caged"]) == (f["delta_min"], f["phi_caged"])
        c = d["config"]
        print(
            f"| {c['n_particles']} | {c['amplitude_mm']} | {c['phase_shift_pi']} | {kind} | {t} + {a} | "
            f"{cd:.0f} | {cf:.0f} | {100 * cd / cf:.0f} % | {'bit for bit' if equal else 'no'} |"
        )
    if tot_f:
        print(f"\nAll pairs: {tot_d:.0f} core-seconds decided against {tot_f:.0f} full ({100 * tot_d / tot_f:.1f} %).")
        for kind, (cd, cf, n) in sorted(groups.items()):
            print(f"{kind}: {n} pairs, {100 * cd / cf:.1f} % of the full runs' core-seconds.")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
