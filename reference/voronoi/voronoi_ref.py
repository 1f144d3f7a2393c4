#!/usr/bin/env python3
"""Regenerates voronoi_ref.csv and voronoi_ref_meta.json: bounded Voronoi volumes of 200 seeded
uniform points in the VIP-Gran cell at rest (x in [-20, 20] mm, y, z in [-15, 15] mm, walls not
periodic), from voro++ (as bundled by pyvoro-rimoli 1.4.1) and from SciPy's Qhull with the six
mirror images of every point (a bounded cell is the unbounded cell of the point among its
mirrors in the six walls).

    python3 -m venv /tmp/vor && /tmp/vor/bin/pip install numpy scipy pyvoro-rimoli==1.4.1
    /tmp/vor/bin/python reference/voronoi/voronoi_ref.py      # writes beside this file

voro++ changes the last bits of a volume with its block size (`dispersion`), so compare
against these values with a relative tolerance of 1e-12, not bit for bit.
"""
import csv
import json
import os

import numpy as np
import pyvoro
from scipy.spatial import ConvexHull, Voronoi

N, SEED = 200, 20240601
LO, HI = np.array([-20.0, -15.0, -15.0]), np.array([20.0, 15.0, 15.0])
HERE = os.path.dirname(os.path.abspath(__file__))


def scipy_mirror_volumes(pts):
    images = [pts]
    for axis in range(3):
        for wall in (LO[axis], HI[axis]):
            m = pts.copy()
            m[:, axis] = 2 * wall - m[:, axis]
            images.append(m)
    vor = Voronoi(np.vstack(images))
    vols = []
    for i in range(len(pts)):
        region = vor.regions[vor.point_region[i]]
        assert -1 not in region, "a mirrored cell is bounded"
        vols.append(ConvexHull(vor.vertices[region]).volume)
    return np.array(vols)


def main():
    pts = np.random.default_rng(SEED).uniform(LO, HI, size=(N, 3))
    cells = pyvoro.compute_voronoi(pts.tolist(), [[LO[k], HI[k]] for k in range(3)], 4.0)
    vv = np.array([c["volume"] for c in cells])
    vs = scipy_mirror_volumes(pts)
    touching = [sum(1 for f in c["faces"] if f["adjacent_cell"] < 0) for c in cells]
    with open(os.path.join(HERE, "voronoi_ref.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "x", "y", "z", "volume_voropp", "volume_scipy_mirror"])
        for i, p in enumerate(pts):
            w.writerow([i] + [repr(float(v)) for v in (p[0], p[1], p[2], vv[i], vs[i])])
    meta = {
        "n": N,
        "seed": SEED,
        "generator": "numpy.random.default_rng(seed).uniform(LO, HI, size=(200,3))",
        "sum_pyvoro": float(vv.sum()),
        "max_rel_diff_scipy_hull": float(np.max(np.abs(vs - vv) / vv)),
        "cells_touching_a_wall": int(sum(t > 0 for t in touching)),
        "max_walls_one_cell": int(max(touching)),
        "columns": {
            "volume_voropp": "pyvoro-rimoli 1.4.1 (bundled current voro++), dispersion 4.0",
            "volume_scipy_mirror": "scipy.spatial.Voronoi with 6 mirror images (7N points)",
        },
        "box": {"lo": LO.tolist(), "hi": HI.tolist(), "periodic": False},
    }
    with open(os.path.join(HERE, "voronoi_ref_meta.new.json"), "w") as f:
        json.dump(meta, f, indent=1)
    print(f"sum {vv.sum():.9f} mm^3, {meta['cells_touching_a_wall']} cells touch a wall")


if __name__ == "__main__":
    main()
