#!/usr/bin/env python3
"""Replays a stopping rule on full runs (issue "Runs that stop when their answer is known",
docs/explore.md "Stopping when decided: a replay"): a run that stops early is a prefix of the
full run of the same seed, so the rule can be tried on records that keep their prefixes.

The rule, fixed before the replay: after k analysed periods (k = 10, 20, …, 60; the transient
stays 60 periods), a criterion is decided when its value from the first k periods lies beyond
its threshold by more than Z = 3 standard errors, the error being the criterion's seed-to-seed
SD at 60 periods (docs/criteria.md, from the replicas) scaled by √(60/k) — the noise of an
average over k periods when the periods' errors average out. A run stops at the first k where
every requested criterion is decided, else at 60.

Values at k: the records' prefix snapshots (every 10 analysed periods) for the phase-averaged
KS and caging; the mean of the per-period series for the dynamic criteria. Records written
before the snapshots existed are left out for KS and caging.

    python3 scripts/stop-replay.py [FOLDER ...]   (default: data/criteria/lhs data/criteria/replicas)
"""
import importlib.util
import math
import os
import sys

Z = 3.0
CHECKS = [10, 20, 30, 40, 50, 60]
# id, record field, prefix field, dynamic series field, threshold, cluster side.
CRITERIA = [
    ("ks", "delta_min", "delta_min", None, 0.0, "below"),
    ("caging", "phi_caged", "phi_caged", None, 0.05, "above"),
    ("immobile", "immobile_layers", None, "immobile_layers", 1.0, "above"),
    ("transport", "transport_ratio", None, "transport_ratio", 1.0, "above"),
]


# The records' reading and the replica noise are criteria-compare.py's.
_spec = importlib.util.spec_from_file_location(
    "criteria_compare", os.path.join(os.path.dirname(os.path.abspath(__file__)), "criteria-compare.py"))
cc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cc)
cluster = cc.cluster


def value_at(run, crit, k):
    cid, _, prefix, series, _, _ = crit
    if k == 60:
        return run["values"][cid]
    if prefix:
        v = [p[prefix] for p in run["prefixes"] if p["periods"] == k]
        return v[0] if v else None
    v = [p[series] for p in run["dyn_series"] if p["period"] < k and p.get(series) is not None]
    return sum(v) / len(v) if v else None


def replay(run, crit, sd):
    """(k at which the criterion is decided, its state then), or None without prefixes."""
    _, _, _, _, t, side = crit
    for k in CHECKS:
        v = value_at(run, crit, k)
        if v is None:
            return None
        if k == 60 or abs(v - t) > Z * sd * math.sqrt(60 / k):
            return k, cluster(v, t, side)
    return None


def main():
    folders = sys.argv[1:] or ["data/criteria/lhs", "data/criteria/replicas"]
    runs = cc.load(folders)
    print(f"{len(runs)} runs with dynamic observables in {', '.join(folders)}; rule: decided at k "
          f"analysed periods when |value − threshold| > {Z:g} · SD60 · √(60/k), k = 10, 20, …, 60.\n")
    print("| criterion | SD60 (seed-to-seed) | runs replayed | mean periods to decide | "
          "states equal to the full run's | disagreements (N, A, θ/π: value at stop → at 60) |")
    print("| --- | --- | --- | --- | --- | --- |")
    stops = {}
    for crit in CRITERIA:
        sd, _ = cc.pooled_replica_sd(runs, crit[0])
        if sd is None:
            continue
        got, bad = [], []
        for i, run in enumerate(runs):
            res = replay(run, crit, sd)
            if res is None:
                continue
            k, state = res
            full = cluster(run["values"][crit[0]], crit[4], crit[5])
            got.append((k, state == full))
            stops.setdefault(i, {})[crit[0]] = k
            if state != full:
                n, a, th = run["key"]
                bad.append(f"{n}, {a:.2f}, {th:.2f}: {value_at(run, crit, k):+.4f} at {k} → "
                           f"{run['values'][crit[0]]:+.4f}")
        if not got:
            continue
        mean_k = sum(k for k, _ in got) / len(got)
        equal = sum(ok for _, ok in got)
        print(f"| {crit[0]} | {sd:.4f} | {len(got)} | {mean_k:.1f} | {equal} of {len(got)} "
              f"({100 * equal / len(got):.1f} %) | {'; '.join(bad) or '—'} |")
    # Core-seconds: a run costs 60 transient + k analysed periods (cost taken proportional to
    # periods), against 120 for the full protocol; a run that must decide several criteria
    # stops at the latest of them.
    for ids in (["ks", "caging"], ["transport"], ["ks", "caging", "immobile", "transport"]):
        ks = [max(s[c] for c in ids) for s in stops.values() if all(c in s for c in ids)]
        if ks:
            share = sum((60 + k) / 120 for k in ks) / len(ks)
            print(f"\nDeciding {' + '.join(ids)}: {len(ks)} runs, mean {sum(ks) / len(ks):.1f} analysed "
                  f"periods, {100 * share:.0f} % of the full protocol's core-seconds "
                  "(the 60-period transient kept).")


if __name__ == "__main__":
    main()
