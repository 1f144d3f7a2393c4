#!/usr/bin/env python3
"""The cost of `stop = "decided"` against the full protocol, measured in one sitting: 5 runs of the
live check that the rule decided and 5 that fell back to the full protocol (a seeded draw,
20261225), each run twice with its shipped seed — `stop = "decided"` and the full protocol —
interleaved in one sweep, so that both see the same machine.

    python3 scripts/stop-cost-plan.py data/stop-replay data/stop-cost
    granclust sweep run --dir data/stop-cost --jobs 2 --threads 2
    python3 scripts/stop-cost.py data/stop-cost
"""
import json
import os
import random
import sys


def main(replay, out):
    plan = json.load(open(os.path.join(replay, "plan.json")))
    decided, fell_back = [], []
    for p in plan["points"]:
        r = json.load(open(os.path.join(replay, "points", f"{p['index']:05}.json")))["record"]
        sd = r["stop_decision"]
        early = sd.get("transient") and sd["transient"]["periods"] < r["config"]["transient"]
        if r.get("stopped_after") and sd["decided"]:
            decided.append(p)
        elif early:
            fell_back.append(p)
    rng = random.Random(20261225)
    chosen = rng.sample(decided, 5) + rng.sample(fell_back, 5)
    points = []
    for p in chosen:
        for stop in ("decided", "full"):
            cfg = dict(p["config"])
            cfg["stop"] = stop
            if stop == "full":
                del cfg["stop"]
            points.append({"index": len(points), "grid_index": p["grid_index"], "replica": p["replica"], "config": cfg})
    os.makedirs(os.path.join(out, "points"), exist_ok=True)
    new = {
        "format": plan["format"],
        "grid_name": "stop-cost",
        "grid_path": "scripts/stop-cost-plan.py",
        "grid_toml": "# The cost of stop = \"decided\" against the full protocol in one sitting: 5 decided and 5\n# fallen-back runs of data/stop-replay, each with stop = \"decided\" and with the full protocol;\n# written by scripts/stop-cost-plan.py.\n",
        "points": points,
    }
    tmp = os.path.join(out, "plan.json.tmp")
    with open(tmp, "w") as f:
        json.dump(new, f, indent=2)
        f.write("\n")
    os.replace(tmp, os.path.join(out, "plan.json"))
    print(f"{len(points)} runs -> {out}/plan.json: " + ", ".join(
        f"({p['config']['n_particles']}, {p['config']['amplitude_mm']}, {p['config']['phase_shift_pi']})" for p in chosen))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
