#!/usr/bin/env python3
"""The criteria comparison's CSV with the collision-count reruns in place (docs/criteria.md,
"The maps"): the rows of the given `granclust sweep collect` CSVs, in order, where a run of
data/criteria/recount (matched by seed, N and A) replaces the transport ratio and its label.

    python3 scripts/criteria-recount-csv.py RECOUNT_DIR CSV... > OUT.csv
"""
import csv
import glob
import json
import os
import sys


def main(recount, paths):
    reruns = {}
    for p in glob.glob(os.path.join(recount, "*.json")):
        r = json.load(open(p))["record"]
        c = r["config"]
        reruns[(str(c["seed"]), c["n_particles"], c["amplitude_mm"])] = r
    out, header, replaced = [], None, 0
    for path in paths:
        rows = csv.DictReader(open(path))
        header = header or rows.fieldnames
        for row in rows:
            r = reruns.get((row["seed"], int(row["n_particles"]), float(row["amplitude_mm"])))
            if r is not None:
                row["transport_ratio"] = repr(r["transport_ratio"])
                row["label_transport"] = "1" if r["transport_ratio"] > 1 else "0"
                replaced += 1
            out.append(row)
    w = csv.DictWriter(sys.stdout, fieldnames=header, lineterminator="\n")
    w.writeheader()
    w.writerows(out)
    print(f"{len(out)} rows, {replaced} from {recount}", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
