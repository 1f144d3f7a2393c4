#!/usr/bin/env python3
"""The table of scripts/compare-liggghts.sh: per point, both codes' mean ± SD over seeds of
δmin, φcaged and the central-slab share, and the agreement rule of docs/liggghts-compare.md.

    python3 scripts/compare_table.py DIR [N:A_MM:THETA_PI ...]
    python3 scripts/compare_table.py --sets REF_LABEL=FOLDER LABEL=FOLDER ...
    python3 scripts/compare_table.py --export DIR OUT

DIR holds granclust/<point>/points/*.json (sweep point files) and liggghts/<point>/seed*.json
(`granclust analyze --out` records). Writes DIR/summary.json and DIR/table.md and prints the
table. Without points, every point folder found in DIR is tabulated, in name order.

With --sets (the cause tests): each FOLDER is one point of one code, a granclust sweep folder
(points/*.json) or a LIGGGHTS point folder (seed*.json); each set is printed with its mean ± SD
and its shift from the first set in units of the combined standard error.

With --export: copies DIR's finished runs to OUT in the same layout, without granclust's
per-frame health figures (`frames`) and LIGGGHTS's work files, so that OUT is small enough to
commit and `compare_table.py OUT` gives the same table.
"""
import glob
import json
import math
import os
import sys

# The agreement rule (docs/liggghts-compare.md, fixed before the runs): a quantity agrees when
# |mean_L − mean_G| ≤ K · max(sqrt(sd_L²/n_L + sd_G²/n_G), FLOOR); a point agrees when all three
# quantities agree and the state of the seed mean is the same in both codes under both criteria.
K = 3.0
FLOOR = {"delta_min": 1e-3, "phi_caged": 1e-3, "slab_share": 1e-3}
QUANTITIES = ("delta_min", "phi_caged", "slab_share")
DELTA_MIN_THRESHOLD = 0.0  # cluster when δmin < 0 (SPEC §2)
PHI_CAGED_THRESHOLD = 0.05  # cluster when φcaged > 0.05 (SPEC §2)


def slab_share(profile):
    """Share of the bead material in the central quarter of the piston gap (the middle k/4 of
    the k slices), averaged over the phases; 0.25 for a uniform gas."""
    shares = []
    for row in profile:
        k = len(row)
        lo, hi = (3 * k) // 8, (5 * k) // 8
        total = sum(row)
        shares.append(sum(row[lo:hi]) / total if total > 0 else float("nan"))
    return sum(shares) / len(shares)


def load(path, code):
    rec = json.load(open(path))
    if code == "granclust":
        rec = rec["record"]
        version, seed = rec["version"], rec["seed"]
    else:
        version = f"LIGGGHTS {rec['liggghts_version']}; analyze {rec['granclust_version']}"
        seed = rec["seed"]
    return {
        "seed": seed,
        "version": version,
        "delta_min": rec["delta_min"],
        "phi_caged": rec["phi_caged"],
        "slab_share": slab_share(rec["profile"]),
    }


def stats(xs):
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else float("nan")
    return m, sd


def state(q, m):
    if q == "delta_min":
        return "cluster" if m < DELTA_MIN_THRESHOLD else "gas"
    return "cluster" if m > PHI_CAGED_THRESHOLD else "gas"


def runs_in(folder, code):
    """The finished runs of `code` in one point's folder: a granclust sweep folder
    (points/*.json) or a LIGGGHTS point folder (seed*.json)."""
    if code == "granclust":
        files = [f for f in sorted(glob.glob(f"{folder}/points/*.json"))
                 if not f.endswith(".error.json")]
    else:
        files = sorted(glob.glob(f"{folder}/seed*.json"))
    return [load(f, code) for f in files]


def load_folder(folder):
    """The runs of one point of one code: a sweep folder or a LIGGGHTS point folder."""
    for code in ("granclust", "liggghts"):
        runs = runs_in(folder, code)
        if runs:
            return code, runs
    sys.exit(f"compare_table: {folder}: no runs (points/*.json or seed*.json)")


def sets(args):
    rows, ref = [], None
    lines = ["| set | code | n | δmin | φcaged | slab share | Δδmin/SE | Δφcaged/SE | Δslab/SE |",
             "|" + "---|" * 9]
    for a in args:
        if "=" not in a:
            sys.exit(f"compare_table: --sets entry '{a}': give LABEL=FOLDER")
        label, folder = a.rsplit("=", 1)
        code, runs = load_folder(folder)
        s = {q: stats([r[q] for r in runs]) for q in QUANTITIES}
        n = len(runs)
        cells = []
        for q in QUANTITIES:
            if ref is None:
                cells.append("")
                continue
            (m0, s0), n0 = ref[0][q], ref[1]
            se = max(math.sqrt(s0 ** 2 / n0 + s[q][1] ** 2 / n), FLOOR[q])
            cells.append(f"{(s[q][0] - m0) / se:+.1f}")
        if ref is None:
            ref = (s, n)
        lines.append(f"| {label} | {code} | {n} | {s['delta_min'][0]:.4f} ± {s['delta_min'][1]:.4f} | "
                     f"{s['phi_caged'][0]:.3f} ± {s['phi_caged'][1]:.3f} | "
                     f"{s['slab_share'][0]:.3f} ± {s['slab_share'][1]:.3f} | " + " | ".join(cells) + " |")
        rows.append({"label": label, "folder": folder, "code": code, "runs": runs, "summary": s})
    lines.append("")
    lines.append("Δ/SE: shift from the first set over sqrt(sd²/n + sd_ref²/n_ref) (floors as the table's).")
    lines.append("Versions: " + "; ".join(sorted({r["version"] for row in rows for r in row["runs"]})))
    print("\n".join(lines))


def export(root, out):
    for f in sorted(glob.glob(f"{root}/granclust/*/points/*.json") + glob.glob(f"{root}/granclust/*/grid.toml")
                    + glob.glob(f"{root}/liggghts/*/seed*.json")):
        if f.endswith(".error.json"):
            continue
        dest = os.path.join(out, os.path.relpath(f, root))
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        if f.endswith(".toml"):
            content = open(f).read()
        else:
            rec = json.load(open(f))
            if "record" in rec:
                rec["record"].pop("frames", None)
            elif "input" in rec:
                # The dump glob of the (deleted) work folder, without the machine's path.
                parts = rec["input"]["file"].split("/")
                rec["input"]["file"] = "/".join(parts[-2:])
                if rec["input"].get("out"):
                    rec["input"]["out"] = "/".join(rec["input"]["out"].split("/")[-2:])
            content = json.dumps(rec, separators=(",", ":"))
        tmp = dest + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(content)
        os.replace(tmp, dest)


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return
    if len(sys.argv) == 4 and sys.argv[1] == "--export":
        return export(sys.argv[2], sys.argv[3])
    if len(sys.argv) > 2 and sys.argv[1] == "--sets":
        return sets(sys.argv[2:])
    if len(sys.argv) < 2:
        sys.exit("usage: compare_table.py DIR [N:A_MM:THETA_PI ...]")
    root = sys.argv[1]
    if not os.path.isdir(root):
        print(f"compare_table.py: DIR = '{root}' is not a folder: give the --dir of "
              "scripts/compare-liggghts.sh (or --sets / --export; --help)", file=sys.stderr)
        sys.exit(2)
    if len(sys.argv) > 2:
        tags = []
        for p in sys.argv[2:]:
            n, a, t = p.split(":")
            tags.append(f"N{n}_A{a}_T{t}")
    else:
        tags = sorted({os.path.basename(d) for c in ("granclust", "liggghts")
                       for d in glob.glob(f"{root}/{c}/N*")})
    rows, lines = [], []
    head = ("| point (N, A, θ/π) | code | n | δmin | φcaged | slab share | "
            "δmin Δ/SE | φcaged Δ/SE | slab Δ/SE | states (KS, caging) | verdict |")
    lines += [head, "|" + "---|" * 11]
    for tag in tags:
        runs = {code: runs_in(f"{root}/{code}/{tag}", code) for code in ("granclust", "liggghts")}
        summ = {}
        for code, rs in runs.items():
            if rs:
                summ[code] = {q: stats([r[q] for r in rs]) for q in QUANTITIES}
                summ[code]["n"] = len(rs)
        row = {"point": tag, "runs": runs, "summary": summ}
        verdict, ratios, states = "incomplete", {}, {}
        if len(summ) == 2 and min(summ[c]["n"] for c in summ) >= 2:
            ok = True
            for q in QUANTITIES:
                (ml, sl), (mg, sg) = summ["liggghts"][q], summ["granclust"][q]
                se = math.sqrt(sl ** 2 / summ["liggghts"]["n"] + sg ** 2 / summ["granclust"]["n"])
                se = max(se, FLOOR[q])
                ratios[q] = (ml - mg) / se
                ok &= abs(ratios[q]) <= K
            for q in ("delta_min", "phi_caged"):
                states[q] = (state(q, summ["liggghts"][q][0]), state(q, summ["granclust"][q][0]))
                ok &= states[q][0] == states[q][1]
            verdict = "agree" if ok else "DISAGREE"
        row.update(verdict=verdict, delta_over_se=ratios, states=states)
        rows.append(row)
        n, a, t = tag[1:].split("_A")[0], tag.split("_A")[1].split("_T")[0], tag.split("_T")[1]
        for code in ("granclust", "liggghts"):
            if code not in summ:
                continue
            s = summ[code]
            fmt = lambda q, d: f"{s[q][0]:.{d}f} ± {s[q][1]:.{d}f}"
            first = code == "granclust"
            st = (" / ".join(f"{states[q][0 if code == 'liggghts' else 1]}" for q in states)
                  if states else "")
            rat = (lambda q: f"{ratios[q]:+.1f}" if (ratios and first) else "")
            lines.append(
                f"| {'%s, %s, %s' % (n, a, t) if first else ''} | {code} | {s['n']} | "
                f"{fmt('delta_min', 4)} | {fmt('phi_caged', 3)} | {fmt('slab_share', 3)} | "
                f"{rat('delta_min')} | {rat('phi_caged')} | {rat('slab_share')} | {st} | "
                f"{verdict if first else ''} |")
    versions = sorted({r["version"] for row in rows for rs in row["runs"].values() for r in rs})
    lines.append("")
    lines.append(f"Rule: |Δ| ≤ {K:g} × max(SE, floor), SE = sqrt(sd_L²/n_L + sd_G²/n_G), floors "
                 + ", ".join(f"{q} {v:g}" for q, v in FLOOR.items())
                 + "; and the states of the seed means equal (KS: δmin < 0; caging: φcaged > 0.05). "
                 "Δ = LIGGGHTS − granclust; SD over seeds.")
    lines.append("Versions: " + "; ".join(versions))
    text = "\n".join(lines) + "\n"
    for name, content in (("table.md", text), ("summary.json", json.dumps(rows, indent=1))):
        tmp = os.path.join(root, f".{name}.tmp")
        with open(tmp, "w") as f:
            f.write(content)
        os.replace(tmp, os.path.join(root, name))
    print(text, end="")


if __name__ == "__main__":
    main()
