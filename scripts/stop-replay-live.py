#!/usr/bin/env python3
"""The live check of `stop = "decided"`: each decided run against the shipped full-protocol run
of the same seed (the same trajectory: the analysis never feeds back into the engine).

    python3 scripts/stop-replay-live.py data/sweeps/vipgran-693 data/stop-replay [BAND.csv]

BAND.csv (optional) is the explore band of the shipped dataset at its points
(`cargo run --release -p granclust-explore --example band -- data/vipgran-693.csv`): a
disagreement is "in the band" when its point's P(wrong) there exceeds 5 %. Prints a Markdown
table per criterion, the disagreements, and the cost against the full protocol.
"""
import csv
import glob
import json
import os
import statistics
import sys

PHI_T = 0.05
SD = {"ks": 0.002394, "caging": 0.013816}


def state(criterion, r):
    if criterion == "ks":
        return "cluster" if r["delta_min"] < 0 else "gas"
    return "cluster" if r["phi_caged"] > PHI_T else "gas"


def value(criterion, r):
    return r["delta_min"] if criterion == "ks" else r["phi_caged"]


def standard_error(values):
    n = len(values)
    mean = sum(values) / n
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return (var / n) ** 0.5


def decision(r, k):
    """granclust_dataset::stop::stop_decision of a record's window after k analysed periods
    (the record's own criteria and series being those of exactly k periods)."""
    series = r["series"][:k]
    per = [p["delta_min"] for p in series if p["delta_min"] is not None]
    batches = [sum(per[i:i + 5]) / 5 for i in range(0, len(per) - len(per) % 5, 5)]
    caged = [p["caged_max"] for p in series if p.get("caged_max") is not None]
    scale = (60 / k) ** 0.5
    e_d = max(SD["ks"] * scale, standard_error(batches) if len(batches) >= 2 else 0.0)
    e_c = max(SD["caging"] * scale, standard_error(caged) if len(caged) >= 3 else 0.0)
    return abs(r["delta_min"]) > 3 * e_d and abs(r["phi_caged"] - PHI_T) > 3 * e_c


def with_fallback(d, r):
    """What the rule with the fallback reports for a run made without it: the decided run's
    record when it decided (its checks at 10 … 50, and at 60 when its transient ended early),
    else the full run of the same seed. Returns (record, periods run, steps, fell back)."""
    sd = d["stop_decision"]
    t = sd["transient"]["periods"] if sd.get("transient") else d["config"]["transient"]
    max_a = d["config"]["periods"] - d["config"]["transient"]
    a = d.get("stopped_after") or max_a
    early = t < d["config"]["transient"]
    if d.get("stopped_after") and sd["decided"] and sd["periods"] == a and a < max_a:
        return d, t + a, d["steps"], False
    if early and decision(d, max_a):
        return d, t + max_a, d["steps"], False
    if not early:
        return d, t + a, d["steps"], False
    return r, r["config"]["periods"], r["steps"], True


def main(shipped, replay, band_path=None):
    full = {}
    for f in glob.glob(os.path.join(shipped, "points", "*.json")):
        r = json.load(open(f))["record"]
        full[r["seed"]] = r
    band = {}
    if band_path:
        for row in csv.DictReader(open(band_path)):
            key = (int(row["n_particles"]), float(row["amplitude_mm"]), float(row["phase_shift_pi"]))
            band[key] = {"ks": float(row["p_wrong_ks"]), "caging": float(row["p_wrong_caging"])}
    plan = json.load(open(os.path.join(replay, "plan.json")))
    replica_grid = {p["grid_index"] for p in plan["points"] if p["replica"] > 0}
    rows = []
    for p in plan["points"]:
        f = os.path.join(replay, "points", f"{p['index']:05}.json")
        if not os.path.exists(f):
            continue
        d = json.load(open(f))["record"]
        r = full[d["seed"]]
        rows.append((p, d, r))
    if not rows:
        sys.exit("no finished decided runs yet")
    n_rep = sum(p["grid_index"] in replica_grid for p, _, _ in rows)
    print(
        f"{len(rows)} decided runs of {len(plan['points'])} planned "
        f"({n_rep} at the 27 replica points, {len(rows) - n_rep} further grid points), "
        "each against the shipped full run of the same seed.\n"
    )
    # Same trajectory: each period's own δmin over the periods both analysed.
    same, compared = 0, 0
    for p, d, r in rows:
        t = d["stop_decision"]["transient"]["periods"] if d["stop_decision"].get("transient") else d["config"]["transient"]
        shift = r["config"]["transient"] - t
        for i, s in enumerate(r["series"]):
            j = i + shift
            if 0 <= j < len(d["series"]):
                compared += 1
                same += s["delta_min"] == d["series"][j]["delta_min"]
    print(
        f"Same trajectory: over the {compared} periods analysed by both a decided run and its full "
        f"run, the period's own δmin is bit-identical in {same}.\n"
    )
    print("| criterion | runs | states equal to the full run's | disagreements in the band (P(wrong) > 5 %) | within 2 seed SDs of the threshold at 60 periods |")
    print("| --- | --- | --- | --- | --- |")
    disagreements = []
    for c in ("ks", "caging"):
        bad = [(p, d, r) for p, d, r in rows if state(c, d) != state(c, r)]
        key = lambda r: (r["config"]["n_particles"], r["config"]["amplitude_mm"], r["config"]["phase_shift_pi"])
        in_band = sum(band.get(key(r), {}).get(c, 0.0) > 0.05 for _, _, r in bad) if band else None
        near = sum(abs(value(c, r) - (0 if c == "ks" else PHI_T)) < 2 * SD[c] for _, _, r in bad)
        eq = len(rows) - len(bad)
        print(
            f"| {c} | {len(rows)} | {eq} of {len(rows)} ({100 * eq / len(rows):.1f} %) | "
            f"{'—' if in_band is None else f'{in_band} of {len(bad)}'} | {near} of {len(bad)} |"
        )
        for p, d, r in bad:
            disagreements.append((c, p, d, r, band.get(key(r), {}).get(c)))
    print()
    if disagreements:
        print("Disagreements (N, A mm, θ/π, replica: decided value after transient + analysed periods → full run's value; P(wrong) in the band):\n")
        for c, p, d, r, pw in disagreements:
            sd = d["stop_decision"]
            t = sd["transient"]["periods"] if sd.get("transient") else d["config"]["transient"]
            a = d.get("stopped_after") or (d["config"]["periods"] - d["config"]["transient"])
            cfg = r["config"]
            pw = "—" if pw is None else f"{pw:.3f}"
            print(
                f"- {c}: ({cfg['n_particles']}, {cfg['amplitude_mm']}, {cfg['phase_shift_pi']}, r{p['replica']}): "
                f"{value(c, d):+.4f} after {t} + {a} → {value(c, r):+.4f} at 60 + 60; P(wrong) {pw}"
            )
        print()
    periods, steps, cs_dec, cs_full, analysed, transient = [], [], [], [], [], []
    decided = 0
    for p, d, r in rows:
        sd = d["stop_decision"]
        t = sd["transient"]["periods"] if sd.get("transient") else d["config"]["transient"]
        a = d.get("stopped_after") or (d["config"]["periods"] - d["config"]["transient"])
        transient.append(t)
        analysed.append(a)
        decided += bool(sd["decided"] and sd["periods"] == a)
        periods.append((t + a) / r["config"]["periods"])
        steps.append(d["steps"] / r["steps"])
        cs_dec.append(d["wall_seconds"] * d["threads"])
        cs_full.append(r["wall_seconds"] * r["threads"])
    print(
        f"Decided (both criteria beyond 3 errors) before the maximum: {decided} of {len(rows)}. "
        f"Mean transient {statistics.mean(transient):.1f} periods (of 60), mean analysis "
        f"{statistics.mean(analysed):.1f} periods (of 60): {100 * statistics.mean(periods):.1f} % of the "
        f"full protocol's periods, {100 * sum(d['steps'] for _, d, _ in rows) / sum(r['steps'] for _, _, r in rows):.1f} % of its "
        f"steps. Core-seconds: {sum(cs_dec):.0f} against {sum(cs_full):.0f} for the shipped full runs "
        f"({100 * sum(cs_dec) / sum(cs_full):.1f} %; those were timed on an earlier engine version, "
        f"{sorted({r['version'] for _, _, r in rows})[0]}, and another machine load)."
    )
    # The rule with the fallback (docs/explore.md, step 3), fixed after plan indices 0–49.
    for label, subset in (
        ("all runs", rows),
        ("blind test (plan index ≥ 50)", [x for x in rows if x[0]["index"] >= 50]),
    ):
        if not subset:
            continue
        print(f"\nWith the fallback, {label}: {len(subset)} runs.\n")
        print("| criterion | states equal to the full run's | disagreements |")
        print("| --- | --- | --- |")
        derived = [(p, with_fallback(d, r), r) for p, d, r in subset]
        for c in ("ks", "caging"):
            bad = [(p, v, r) for p, v, r in derived if state(c, v[0]) != state(c, r)]
            eq = len(subset) - len(bad)
            text = "; ".join(
                f"({r['config']['n_particles']}, {r['config']['amplitude_mm']}, {r['config']['phase_shift_pi']}, r{p['replica']}): "
                f"{value(c, v[0]):+.4f} after {v[1]} periods → {value(c, r):+.4f}"
                for p, v, r in bad
            ) or "—"
            print(f"| {c} | {eq} of {len(subset)} ({100 * eq / len(subset):.1f} %) | {text} |")
        fell = sum(v[3] for _, v, _ in derived)
        share_p = sum(v[1] for _, v, _ in derived) / sum(r["config"]["periods"] for _, _, r in derived)
        share_s = sum(v[2] for _, v, _ in derived) / sum(r["steps"] for _, _, r in derived)
        print(
            f"\n{fell} of {len(subset)} fall back to the full protocol; the rule runs "
            f"{100 * share_p:.1f} % of the full protocols' periods, {100 * share_s:.1f} % of their steps."
        )


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(*sys.argv[1:])
