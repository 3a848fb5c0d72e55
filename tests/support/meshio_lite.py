"""Reads triangle meshes from OBJ and OFF files into numpy arrays (polygons fan-triangulated),
for the scripts; the Blender CLI reads meshes through Blender instead."""
from __future__ import annotations

import numpy as np


def _fan(poly):
    return [(poly[0], poly[i], poly[i + 1]) for i in range(1, len(poly) - 1)]


def read_obj(path):
    verts, faces = [], []
    with open(path, "r", errors="replace") as fh:
        for line in fh:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                faces.extend(_fan(idx))
    return np.asarray(verts, np.float64), np.asarray(faces, np.int64).reshape(-1, 3)


def read_off(path):
    with open(path, "r", errors="replace") as fh:
        tokens = [t for line in fh for t in line.split("#")[0].split()]
    if not tokens or not tokens[0].endswith("OFF"):
        raise ValueError(f"{path}: not an OFF file")
    pos = 1
    nv, nf = int(tokens[pos]), int(tokens[pos + 1])
    pos += 3
    verts = np.asarray(tokens[pos:pos + 3 * nv], np.float64).reshape(nv, 3)
    pos += 3 * nv
    faces = []
    for _ in range(nf):
        n = int(tokens[pos])
        faces.extend(_fan([int(t) for t in tokens[pos + 1:pos + 1 + n]]))
        pos += 1 + n
    return verts, np.asarray(faces, np.int64).reshape(-1, 3)


def read_mesh(path):
    path = str(path)
    if path.lower().endswith(".obj"):
        return read_obj(path)
    if path.lower().endswith(".off"):
        return read_off(path)
    raise ValueError(f"{path}: only .obj and .off meshes are read here")

