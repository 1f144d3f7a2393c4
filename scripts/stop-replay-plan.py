#!/usr/bin/env python3
"""The plan of the live check of `stop = "decided"` against the shipped dataset.

A decided run follows the trajectory of the full run of the same seed, so the shipped
full-protocol records are its reference. This writes a sweep folder whose points are shipped
dataset runs, each with its own seed and configuration and `stop = "decided"`:

- every run of the 27 replica points (3 seeds each: 81 runs), and
- 60 further grid points, weighted toward the boundary: 40 drawn among the points whose
  shipped δmin or φcaged lies within 3 seed-to-seed SDs of its threshold, 20 among the rest
  (seeded draw, 20261225),

in one seeded shuffled order, so that any prefix of the sweep is a sample of both sets.

    python3 scripts/stop-replay-plan.py data/sweeps/vipgran-693 data/stop-replay
    granclust sweep run --dir data/stop-replay --jobs 2 --threads 2
    python3 scripts/stop-replay-live.py data/sweeps/vipgran-693 data/stop-replay
"""
import json
import os
import random
import sys

SD = (0.002394, 0.013816)  # seed-to-seed SDs at 60 periods (granclust_dataset::stop::STOP_NOISE)
PHI_T = 0.05


def main(shipped, out):
    plan = json.load(open(os.path.join(shipped, "plan.json")))
    points = plan["points"]
    records = {}
    for p in points:
        f = os.path.join(shipped, "points", f"{p['index']:05}.json")
        records[p["index"]] = json.load(open(f))["record"]
    replica_grid = {p["grid_index"] for p in points if p["replica"] > 0}
    replica_runs = [p for p in points if p["grid_index"] in replica_grid]
    others = [p for p in points if p["grid_index"] not in replica_grid]

    def z(p):
        r = records[p["index"]]
        return min(abs(r["delta_min"]) / SD[0], abs(r["phi_caged"] - PHI_T) / SD[1])

    rng = random.Random(20261225)
    near = sorted((p for p in others if z(p) < 3), key=lambda p: p["index"])
    far = sorted((p for p in others if z(p) >= 3), key=lambda p: p["index"])
    chosen = replica_runs + rng.sample(near, 40) + rng.sample(far, 20)
    rng.shuffle(chosen)
    new_points = []
    for i, p in enumerate(chosen):
        cfg = dict(p["config"])
        cfg["stop"] = "decided"
        new_points.append(
            {"index": i, "grid_index": p["grid_index"], "replica": p["replica"], "config": cfg}
        )
    text = (
        "# The live check of stop = \"decided\" (docs/explore.md, \"Stopping when decided\"):\n"
        f"# {len(replica_runs)} runs of the {len(replica_grid)} replica points and 60 further grid points\n"
        "# of data/sweeps/vipgran-693 (40 within 3 seed SDs of a threshold, 20 beyond),\n"
        "# each with its shipped seed and configuration and stop = \"decided\";\n"
        "# written by scripts/stop-replay-plan.py. grid_index and replica are the shipped run's.\n"
    )
    os.makedirs(os.path.join(out, "points"), exist_ok=True)
    new_plan = {
        "format": plan["format"],
        "grid_name": "stop-replay",
        "grid_path": "scripts/stop-replay-plan.py",
        "grid_toml": text,
        "points": new_points,
    }
    tmp = os.path.join(out, "plan.json.tmp")
    with open(tmp, "w") as f:
        json.dump(new_plan, f, indent=2)
        f.write("\n")
    os.replace(tmp, os.path.join(out, "plan.json"))
    print(
        f"{len(new_points)} runs: {len(replica_runs)} replica runs, 40 of {len(near)} near the "
        f"boundary, 20 of {len(far)} beyond -> {out}/plan.json"
    )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
