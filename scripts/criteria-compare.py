#!/usr/bin/env python3
"""Every criterion on the same runs (docs/criteria.md): for the six criteria of the table of
criteria (KS and caging, each phase-averaged and frame-wise; dynamic caging; energy transport)
on the runs of an explore or sweep folder whose records carry the dynamic observables:

- the cluster share and the agreement matrix (share of runs with equal states, pairwise);
- the noise of each criterion: the pooled seed-to-seed SD where the folder holds replicas
  (several runs at one point), and a within-run estimate for every run: the standard error of
  the run's mean from 6 blocks of 10 analysed periods (batch means), for the criteria whose
  value is a mean over periods (the dynamic ones);
- the sharpness: the share of runs within 2 noise SD of the threshold (the runs whose state the
  noise could flip) and the median |value − threshold| / SD; and the jump across the boundary:
  over nearest-neighbour pairs of points in different states, the median |Δvalue| / SD;
- the sensitivity to the analysed periods: each criterion from the first 20 analysed periods
  (a prefix of the same runs) against all 60, where the records give it (the per-period series
  for the frame-wise estimators and the dynamic criteria, the prefix snapshots for the
  phase-averaged ones): mean shift and the share of states that change.

- with `--dt-pair DIR`: the sensitivity to δt, each run of DIR (another δt) against the run of
  the same point and seed in the folders, per criterion: the difference, over the noise SD, and
  whether the state changes.

Reads only committed records; no simulation.

    python3 scripts/criteria-compare.py [--dt-pair DIR] [--recount DIR] [FOLDER ...]   (default: data/criteria/lhs)
"""
import glob
import json
import math
import os
import sys

# The table of criteria (crates/criteria/src/lib.rs): id, record field, threshold, cluster side.
CRITERIA = [
    ("ks", "delta_min", 0.0, "below"),
    ("ks_frame", "delta_min_frame", 0.0, "below"),
    ("caging", "phi_caged", 0.05, "above"),
    ("caging_frame", "phi_caged_frame", 0.05, "above"),
    ("immobile", "immobile_layers", 1.0, "above"),
    ("transport", "transport_ratio", 1.0, "above"),
]
# Seed-to-seed SD of the static criteria on the shipped dataset's 27 replica points × 3 seeds
# (data/README.md "Two estimators per criterion"; `scripts/ks-estimators.py`), the prior the
# explore specs carry.
SHIPPED_NOISE = {"ks": 0.002394, "caging": 0.013816, "ks_frame": 0.00459, "caging_frame": 0.0201}


def cluster(value, threshold, side):
    return value < threshold if side == "below" else value > threshold


def load(folders, recount=None):
    """The runs of the folders; with `recount`, a folder of reruns named
    `<folder>-<index>.json` (data/criteria/recount), each in place of the run it reran."""
    runs = []
    for folder in folders:
        for path in sorted(glob.glob(os.path.join(folder, "points", "*.json"))):
            if recount:
                rerun = os.path.join(recount, f"{os.path.basename(os.path.normpath(folder))}-"
                                     f"{os.path.basename(path)}")
                if os.path.exists(rerun):
                    path = rerun
            r = json.load(open(path))["record"]
            if "dynamics" not in r:
                continue
            c = r["config"]
            runs.append({
                "key": (c["n_particles"], c["amplitude_mm"], c["phase_shift_pi"]),
                "seed": c["seed"],
                "values": {cid: r.get(field) for cid, field, _, _ in CRITERIA},
                "series": r.get("series", []),
                "dyn_series": r["dynamics"].get("series", []),
                "prefixes": r.get("prefixes", []),
                "wall": r["wall_seconds"],
                "dt": r["config"].get("dt_s") or r.get("dt"),
            })
    return runs


def prefix_value(run, cid, periods):
    """The criterion from the first `periods` analysed periods, where the series give it."""
    s = [p for p in run["series"] if p["period"] < periods]
    d = [p for p in run["dyn_series"] if p["period"] < periods]
    if cid == "ks_frame":
        v = [p["delta_min"] for p in s if p.get("delta_min") is not None]
        return min(v) if v else None
    if cid in ("ks", "caging"):
        # The phase-averaged estimators: from the record's prefix snapshots (every 10 analysed
        # periods; records written before them have none), the full run's own value at 60.
        if periods >= 60:
            return run["values"][cid]
        field = {"ks": "delta_min", "caging": "phi_caged"}[cid]
        v = [p[field] for p in run["prefixes"] if p["periods"] == periods]
        return v[0] if v else None
    if cid == "caging_frame":
        v = [p["caged_max"] for p in s if p.get("caged_max") is not None]
        return max(v) if v else None
    field = {"immobile": "immobile_layers", "transport": "transport_ratio"}.get(cid)
    if field is None:
        return None
    v = [p[field] for p in d if p.get(field) is not None]
    return sum(v) / len(v) if v else None


def block_se(run, cid, block=10):
    """Batch-means standard error of the run's mean of a per-period value (dynamic criteria)."""
    field = {"immobile": "immobile_layers", "transport": "transport_ratio"}.get(cid)
    if field is None:
        return None
    v = [p[field] for p in run["dyn_series"] if p.get(field) is not None]
    blocks = [sum(v[i:i + block]) / block for i in range(0, len(v) - block + 1, block)]
    if len(blocks) < 3:
        return None
    m = sum(blocks) / len(blocks)
    sd = math.sqrt(sum((b - m) ** 2 for b in blocks) / (len(blocks) - 1))
    return sd / math.sqrt(len(blocks))


def pooled_replica_sd(runs, cid):
    groups = {}
    for r in runs:
        v = r["values"][cid]
        if v is not None:
            groups.setdefault(r["key"], []).append(v)
    ss, dof = 0.0, 0
    for g in groups.values():
        if len(g) > 1:
            m = sum(g) / len(g)
            ss += sum((x - m) ** 2 for x in g)
            dof += len(g) - 1
    return (math.sqrt(ss / dof), dof) if dof else (None, 0)


def fmt(v, digits=4):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def main():
    args = sys.argv[1:]
    pair_dir = None
    if "--dt-pair" in args:
        i = args.index("--dt-pair")
        pair_dir = args[i + 1]
        del args[i:i + 2]
    recount = None
    if "--recount" in args:
        i = args.index("--recount")
        recount = args[i + 1]
        del args[i:i + 2]
    folders = args or ["data/criteria/lhs"]
    runs = load(folders, recount)
    if not runs:
        sys.exit(f"no run records with dynamic observables in {', '.join(folders)}")
    first = {}
    for r in runs:
        first.setdefault(r["key"], r)
    points = list(first.values())
    replaced = f"; {recount}'s reruns in place of the runs they reran" if recount else ""
    print(f"{len(runs)} runs at {len(points)} points ({', '.join(folders)}{replaced}); "
          f"mean wall time {sum(r['wall'] for r in runs) / len(runs):.0f} s per run.\n")

    print("| criterion | rule | runs | cluster share | noise SD (source) | runs within 2 SD of the threshold | median \\|v − t\\|/SD |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    noise = {}
    for cid, field, t, side in CRITERIA:
        vals = [p["values"][cid] for p in points if p["values"][cid] is not None]
        if not vals:
            continue
        sd, dof = pooled_replica_sd(runs, cid)
        source = f"seed-to-seed, {dof} dof"
        if sd is None:
            ses = [block_se(p, cid) for p in points]
            ses = [s for s in ses if s is not None]
            if ses:
                sd = math.sqrt(sum(s * s for s in ses) / len(ses))
                source = "within-run block SE, RMS"
            elif cid in SHIPPED_NOISE:
                sd = SHIPPED_NOISE[cid]
                source = "shipped dataset's replicas"
        noise[cid] = sd
        share = sum(cluster(v, t, side) for v in vals) / len(vals)
        near = sum(abs(v - t) < 2 * sd for v in vals) / len(vals) if sd else None
        z = sorted(abs(v - t) / sd for v in vals) if sd else None
        med = z[len(z) // 2] if z else None
        op = "<" if side == "below" else ">"
        print(f"| {cid} | {field} {op} {t:g} | {len(vals)} | {share:.2f} | {fmt(sd)} ({source}) | "
              f"{fmt(near, 2)} | {fmt(med, 1)} |")

    jump_table(points, noise)

    print("\nAgreement matrix: share of points where the two criteria give the same state.\n")
    ids = [c[0] for c in CRITERIA]
    print("| | " + " | ".join(ids) + " |")
    print("| --- " * (len(ids) + 1) + "|")
    for a, _, ta, sa in CRITERIA:
        row = []
        for b, _, tb, sb in CRITERIA:
            pairs = [(p["values"][a], p["values"][b]) for p in points
                     if p["values"][a] is not None and p["values"][b] is not None]
            same = sum(cluster(x, ta, sa) == cluster(y, tb, sb) for x, y in pairs)
            row.append(fmt(same / len(pairs), 2) if pairs else "—")
        print(f"| {a} | " + " | ".join(row) + " |")

    print("\nAnalysed periods: the first 20 against all 60 (prefixes of the same runs).\n")
    print("| criterion | runs | mean (20 − 60) | SD of (20 − 60) | states changed |")
    print("| --- | --- | --- | --- | --- |")
    for cid, field, t, side in CRITERIA:
        pairs = []
        for p in points:
            a, b = prefix_value(p, cid, 20), prefix_value(p, cid, 60)
            if a is not None and b is not None:
                pairs.append((a, b))
        if not pairs:
            continue
        diff = [a - b for a, b in pairs]
        m = sum(diff) / len(diff)
        sd = math.sqrt(sum((d - m) ** 2 for d in diff) / max(len(diff) - 1, 1))
        flips = sum(cluster(a, t, side) != cluster(b, t, side) for a, b in pairs)
        print(f"| {cid} | {len(pairs)} | {m:+.4f} | {sd:.4f} | {flips} of {len(pairs)} |")

    if pair_dir:
        dt_pairs(runs, load([pair_dir], recount), noise, pair_dir)


def jump_table(points, noise):
    """The jump across the boundary over the noise: for each point its nearest neighbour in the
    box scaled to the unit cube (N, A, θ); over the neighbour pairs on opposite sides of a
    criterion's threshold, the median |Δvalue| / SD (a sharp criterion jumps by many SDs between
    neighbours across its boundary) and the pairs' median distance."""
    if len(points) < 3:
        return
    lo = [min(p["key"][k] for p in points) for k in range(3)]
    hi = [max(p["key"][k] for p in points) for k in range(3)]
    unit = [[(p["key"][k] - lo[k]) / ((hi[k] - lo[k]) or 1.0) for k in range(3)] for p in points]
    nn = []
    for i, a in enumerate(unit):
        d, j = min((math.dist(a, b), j) for j, b in enumerate(unit) if j != i)
        if (min(i, j), max(i, j)) not in [(x, y) for x, y, _ in nn]:
            nn.append((min(i, j), max(i, j), d))
    print("\nJump across the boundary: nearest-neighbour pairs of points (box scaled to the unit "
          f"cube, {len(nn)} pairs) whose states differ; |Δ| over the noise SD.\n")
    print("| criterion | pairs across | median \\|Δ\\|/SD | median distance (unit cube) |")
    print("| --- | --- | --- | --- |")
    for cid, _, t, side in CRITERIA:
        sd = noise.get(cid)
        across = []
        for i, j, d in nn:
            a, b = points[i]["values"][cid], points[j]["values"][cid]
            if a is None or b is None or not sd:
                continue
            if cluster(a, t, side) != cluster(b, t, side):
                across.append((abs(a - b) / sd, d))
        if not across:
            print(f"| {cid} | 0 | — | — |")
            continue
        z = sorted(x for x, _ in across)
        dist = sorted(x for _, x in across)
        print(f"| {cid} | {len(across)} | {z[len(z) // 2]:.1f} | {dist[len(dist) // 2]:.2f} |")


def dt_pairs(runs, candidates, noise, pair_dir):
    """Each candidate run against the reference run of the same point and seed."""
    by = {(r["key"], r["seed"]): r for r in runs}
    pairs = [(by[(c["key"], c["seed"])], c) for c in candidates if (c["key"], c["seed"]) in by]
    if not pairs:
        print(f"\nno run of {pair_dir} has a run of the same point and seed in the folders")
        return
    print(f"\nTime step: {len(pairs)} runs of {pair_dir} against the runs of the same point and seed "
          "(same insertion, another δt: the trajectories part, so the difference holds the seed "
          "scatter too). Δ = candidate − reference, in units of the noise SD above; with no effect of "
          "δt, Δ is the difference of two independent runs, whose mean |Δ|/SD is 2/√π = 1.13.\n")
    print("| N | A (mm) | θ/π | " + " | ".join(f"{c[0]} Δ (Δ/SD)" for c in CRITERIA) + " |")
    print("| --- " * (3 + len(CRITERIA)) + "|")
    flips = {c[0]: 0 for c in CRITERIA}
    zs = {c[0]: [] for c in CRITERIA}
    for ref, cand in sorted(pairs, key=lambda p: p[0]["key"]):
        cells = []
        for cid, _, t, side in CRITERIA:
            a, b = ref["values"][cid], cand["values"][cid]
            if a is None or b is None:
                cells.append("—")
                continue
            z = (b - a) / noise[cid] if noise.get(cid) else float("nan")
            zs[cid].append(abs(z))
            flip = cluster(a, t, side) != cluster(b, t, side)
            flips[cid] += flip
            cells.append(f"{b - a:+.4f} ({z:+.1f}){' **flip**' if flip else ''}")
        n, a_mm, th = ref["key"]
        print(f"| {n} | {a_mm:g} | {th:g} | " + " | ".join(cells) + " |")
    print("\n| criterion | mean \\|Δ\\|/SD | states changed |")
    print("| --- | --- | --- |")
    for cid, *_ in CRITERIA:
        z = zs[cid]
        if z:
            print(f"| {cid} | {sum(z) / len(z):.2f} | {flips[cid]} of {len(z)} |")


if __name__ == "__main__":
    main()
