"""Procedural test surfaces for the scripts and tests (the first three as tests/cpp/surface_fixtures.hpp):
sphere, torus, open cylinder (two boundary loops); and two with UV maps for bakes: the flat unit square
and a latitude-longitude sphere."""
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


def flat_square(quads=16):
    """The unit square in z = 0 as a regular grid of quads split into triangles, counter-clockwise
    seen from +z. Returns vertices (V, 3), faces (F, 3) and per-corner UVs (F, 3, 2) = (x, y)."""
    t = np.linspace(0.0, 1.0, quads + 1)
    x, y = np.meshgrid(t, t, indexing="xy")
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i, j = np.meshgrid(np.arange(quads), np.arange(quads), indexing="xy")
    a = (j * (quads + 1) + i).ravel()  # lower-left corner of each quad
    b, c, d = a + 1, a + quads + 2, a + quads + 1  # lower-right, upper-right, upper-left
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    uvs = vertices[faces][:, :, :2].astype(np.float32)
    return vertices, faces, uvs


def uv_sphere(columns=64, rows=32, radius=1.0):
    """A closed latitude-longitude sphere (one vertex per pole, the seam's vertices shared) with
    per-corner UVs u = longitude / 2 pi, v = (latitude + pi / 2) / pi (the seam's corners at u = 1).
    Returns vertices (V, 3), faces (F, 3) counter-clockwise seen from outside, uvs (F, 3, 2)."""
    lat = np.pi * (np.arange(1, rows) / rows - 0.5)  # the rings between the poles
    lon = 2 * np.pi * np.arange(columns) / columns
    ring = np.stack([np.cos(lat)[:, None] * np.cos(lon)[None, :], np.cos(lat)[:, None] * np.sin(lon)[None, :],
                     np.repeat(np.sin(lat)[:, None], columns, axis=1)], axis=2).reshape(-1, 3)
    south, north = len(ring), len(ring) + 1
    vertices = radius * np.concatenate([ring, [[0, 0, -1], [0, 0, 1]]])
    index = lambda r, c: r * columns + c % columns
    faces, uvs = [], []
    corner_uv = lambda r, c: (c / columns, (r + 1) / rows)  # ring r sits at v = (r + 1) / rows
    for c in range(columns):
        faces.append((south, index(0, c + 1), index(0, c)))
        uvs.append([((c + 0.5) / columns, 0.0), corner_uv(0, c + 1), corner_uv(0, c)])
        faces.append((north, index(rows - 2, c), index(rows - 2, c + 1)))
        uvs.append([((c + 0.5) / columns, 1.0), corner_uv(rows - 2, c), corner_uv(rows - 2, c + 1)])
        for r in range(rows - 2):
            a, b, d, e = index(r, c), index(r, c + 1), index(r + 1, c), index(r + 1, c + 1)
            faces += [(a, b, e), (a, e, d)]
            uvs += [[corner_uv(r, c), corner_uv(r, c + 1), corner_uv(r + 1, c + 1)],
                    [corner_uv(r, c), corner_uv(r + 1, c + 1), corner_uv(r + 1, c)]]
    return vertices, np.array(faces, np.int32), np.array(uvs, np.float32)


def moebius(n=12):
    """A Moebius strip of n quads split in two: orientable nowhere (the remesher's input check refuses it)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = []
    for a in t:
        for s in (-0.3, 0.3):
            v.append([(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a), s * np.sin(a / 2)])
    f = []
    for i in range(n):
        a, b = 2 * i, 2 * i + 1
        c, d = (2 * i + 2, 2 * i + 3) if i + 1 < n else (1, 0)  # the half twist: the sides swap as it closes
        f += [(a, c, b), (b, c, d)]
    return np.array(v), np.array(f)


PROCEDURAL = {"sphere": sphere, "torus": torus, "cylinder": cylinder}
