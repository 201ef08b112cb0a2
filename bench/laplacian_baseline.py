#!/usr/bin/python3
"""A plain Laplacian smoothing baseline for the benchmark tables.

Usage: laplacian_baseline.py IN OUT.vtk [--iterations N]

Every interior vertex (on no boundary quad) moves to the mean of its
edge neighbours, N times (default 20, Jacobi sweeps); boundary vertices stay.
Reads with meshio (MEDIT, VTK, MSH), writes legacy VTK for `hexframe quality`.
This is the textbook smoother the optimizer is compared against, kept out of
the product on purpose: it is not part of hexframe.
"""
import argparse
import sys

import meshio
import numpy as np

FACES = [(0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)]
EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--iterations", type=int, default=20)
    a = ap.parse_args()
    m = meshio.read(a.input)
    hexes = np.concatenate([c.data for c in m.cells if c.type == "hexahedron"])
    pts = m.points[:, :3].astype(float).copy()

    keys = {}
    for h in hexes:
        for f in FACES:
            k = tuple(sorted(h[list(f)]))
            keys[k] = keys.get(k, 0) + 1
    boundary = np.zeros(len(pts), bool)
    for k, n in keys.items():
        if n == 1:
            boundary[list(k)] = True
    used = np.zeros(len(pts), bool)
    used[hexes.ravel()] = True
    e = np.array([(h[i], h[j]) for h in hexes for i, j in EDGES])
    e = np.unique(np.sort(e, axis=1), axis=0)
    free = used & ~boundary
    for _ in range(a.iterations):
        s = np.zeros_like(pts)
        n = np.zeros(len(pts))
        np.add.at(s, e[:, 0], pts[e[:, 1]])
        np.add.at(s, e[:, 1], pts[e[:, 0]])
        np.add.at(n, e[:, 0], 1)
        np.add.at(n, e[:, 1], 1)
        pts[free] = s[free] / n[free, None]
    meshio.write(a.output, meshio.Mesh(pts, [("hexahedron", hexes)]), file_format="vtk", binary=False)


if __name__ == "__main__":
    sys.exit(main())
