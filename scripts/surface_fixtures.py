"""Procedural test surfaces for the surface-side scripts (the same shapes as tests/cpp/surface_fixtures.hpp):
sphere, torus, open cylinder (two boundary loops)."""
from __future__ import annotations

import numpy as np


def sphere(n=6):
    """Octahedron refined n times by midpoint splits, projected on the unit sphere (8 * 4**n faces)."""
    v = [np.array(p, float) for p in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]]
    f = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    for _ in range(n):
        mids, out = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in mids:
                p = v[a] + v[b]
                v.append(p / np.linalg.norm(p))
                mids[key] = len(v) - 1
            return mids[key]

        for a, b, c in f:
            x, y, z = mid(a, b), mid(b, c), mid(c, a)
            out += [(x, y, z), (a, x, z), (b, y, x), (c, z, y)]
        f = out
    return np.array(v), np.array(f, np.int64)


def torus(n=120, m=48, big=1.0, small=0.4):
    """Periodic lattice on a torus, n x m vertices."""
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    u, w = 2 * np.pi * i / n, 2 * np.pi * j / m
    v = np.stack([(big + small * np.cos(w)) * np.cos(u), (big + small * np.cos(w)) * np.sin(u), small * np.sin(w)], -1)
    idx = lambda a, b: (a % n) * m + (b % m)
    f = []
    for a in range(n):
        for b in range(m):
            f += [(idx(a, b), idx(a + 1, b), idx(a, b + 1)), (idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1))]
    return v.reshape(-1, 3), np.array(f, np.int64)


def cylinder(n=120, m=60, radius=1.0, height=2.0):
    """Open cylinder, n around and m rows: two boundary loops."""
    v = [(radius * np.cos(2 * np.pi * (i + 0.5 * j) / n), radius * np.sin(2 * np.pi * (i + 0.5 * j) / n),
          height * j / (m - 1)) for j in range(m) for i in range(n)]
    f = []
    for j in range(m - 1):
        for i in range(n):
            a, b, c, d = j * n + i, j * n + (i + 1) % n, (j + 1) * n + i, (j + 1) * n + (i + 1) % n
            f += [(a, b, c), (b, d, c)]
    return np.array(v), np.array(f, np.int64)


PROCEDURAL = {"sphere": sphere, "torus": torus, "cylinder": cylinder}
