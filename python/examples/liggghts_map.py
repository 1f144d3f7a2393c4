"""Criteria of a LIGGGHTS (or LAMMPS, or granclust) dump with plain numpy, and the (N, A) phase
map at θ = π from the shipped models, with matplotlib.

    pip install ./python matplotlib
    python python/examples/liggghts_map.py 'run/vipgran.dump.*' --timestep 1.0101e-5 \
        --amplitude-mm 5 --phase-pi 1 --transient-periods 20
    python python/examples/liggghts_map.py      # the repository's small test dump

A LIGGGHTS dump (`dump custom ... id x y z vx vy vz`, one file per step) has no time and no
radius: give --timestep (t = TIMESTEP × timestep) and the radius (--radius-mm, 0.5 by default).
"""

import argparse
import glob
import re
from pathlib import Path

import numpy as np

import granclust

ROOT = Path(__file__).resolve().parents[2]


def read_dump(pattern, timestep=None):
    """Times (F,), positions (F, N, 3) and radii (N,) or None, from one dump file or a glob of
    per-step files (sorted by the last number in the name), each frame sorted by id."""
    files = sorted(glob.glob(pattern), key=lambda f: int((re.findall(r"\d+", f) or ["0"])[-1]))
    times, frames, radii = [], [], None
    for name in files:
        lines = Path(name).read_text().splitlines()
        i = 0
        while i < len(lines):
            t = step = n = cols = None
            while not lines[i].startswith("ITEM: ATOMS"):
                item = lines[i]
                if item == "ITEM: TIME":
                    t = float(lines[i + 1])
                elif item == "ITEM: TIMESTEP":
                    step = int(lines[i + 1])
                elif item == "ITEM: NUMBER OF ATOMS":
                    n = int(lines[i + 1])
                i += 4 if item.startswith("ITEM: BOX BOUNDS") else 2
            cols = lines[i].split()[2:]
            block = np.loadtxt(lines[i + 1 : i + 1 + n], ndmin=2)
            block = block[np.argsort(block[:, cols.index("id")])]
            frames.append(block[:, [cols.index(c) for c in ("x", "y", "z")]])
            if "radius" in cols:
                radii = block[:, cols.index("radius")]
            times.append(step * timestep if timestep is not None else t)
            i += 1 + n
    return np.array(times), np.array(frames), radii


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dump", nargs="?", default=str(ROOT / "crates/cli/tests/data/n40.dump"))
    ap.add_argument("--timestep", type=float, help="s; t = TIMESTEP × timestep (LIGGGHTS)")
    ap.add_argument("--amplitude-mm", type=float, default=5.0)
    ap.add_argument("--phase-pi", type=float, default=1.0)
    ap.add_argument("--frames-per-period", type=int, default=None)
    ap.add_argument("--transient-periods", type=int, default=0)
    ap.add_argument("--radius-mm", type=float, default=0.5)
    ap.add_argument("--out", default="phase-map.png")
    a = ap.parse_args()

    times, frames, radii = read_dump(a.dump, a.timestep)
    # The repository's test dump has 4 frames per period; a camera-like dump has 60.
    fpp = a.frames_per_period or (4 if a.dump.endswith("n40.dump") else 60)
    c = granclust.criteria(frames, times, a.amplitude_mm, a.phase_pi, radii=radii,
                           radius_mm=a.radius_mm, frames_per_period=fpp,
                           transient_periods=a.transient_periods, slices=40)
    print(f"{frames.shape[1]} beads, {c['frames_analysed']} frames analysed: "
          f"δmin = {c['delta_min']:+.4f} ({c['state_ks']}), "
          f"φcaged = {c['phi_caged']:.4f} ({c['state_caging']})")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n, amp = np.meshgrid(np.linspace(1834, 5643, 80), np.linspace(2.0, 5.0, 60))
    p = granclust.load_models().predict(n.ravel(), amp.ravel(), np.ones(n.size))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, (crit, target, label) in zip(
        axes, [("ks", "delta_min", "δmin"), ("caging", "phi_caged", "φcaged")]
    ):
        z = p[f"{crit}_{target}"].reshape(n.shape)
        im = ax.pcolormesh(n, amp, z, shading="auto", cmap="coolwarm_r" if crit == "ks" else "magma")
        thr = 0.0 if crit == "ks" else 0.05
        ax.contour(n, amp, z, levels=[thr], colors="k", linestyles="--")
        ax.set(xlabel="N", ylabel="A (mm)", title=f"{label} at θ = π (dashed: the boundary)")
        fig.colorbar(im, ax=ax, label=label)
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
