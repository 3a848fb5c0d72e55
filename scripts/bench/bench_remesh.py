#!/usr/bin/env python3
"""Remeshing beside its peers, in one run: surfsynth's remesh (modes "off" and "auto") against
gpytoolbox's remesh_botsch (Botsch and Kobbelt 2004, 10 iterations) and pymeshlab's isotropic explicit
remeshing (10 iterations), at the same target face count on the same meshes.

    bench_remesh.py [--data DIR] [--faces 30000 130000] [--meshes NAME ...] [--json OUT.json]

The peers are installed by this script's own setup step, into a virtual environment under
~/.cache/surfsynth/bench-env (pinned versions; the core never uses them); the script re-runs itself
there. Meshes: the shared spot (genus 0) and bob (genus 1) when DIR/meshes has them (DIR from --data or
$SURFSYNTH_DATA), and always the procedural sphere (genus 0) and torus chain of genus 3.

Prints a markdown table: seconds, faces, smallest and 1st-percentile angle, valence-6 share,
whether 2-colourable (surfsynth "auto" only) and runs made."""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

PEERS = ["gpytoolbox==0.3.8", "pymeshlab==2025.7.post1"]

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import bench_env  # noqa: E402


def angles_deg(v, f):
    import numpy as np

    p = v[f]
    out = []
    for i in range(3):
        a, b = p[:, (i + 1) % 3] - p[:, i], p[:, (i + 2) % 3] - p[:, i]
        c = (a * b).sum(1) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
        out.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.concatenate(out)


def valence6(v, f):
    import numpy as np

    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), 1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    boundary = np.zeros(len(v), bool)
    boundary[unique[count == 1].ravel()] = True
    valence = np.bincount(unique.ravel(), minlength=len(v))
    used = valence > 0
    interior = used & ~boundary
    return float((valence[interior] == 6).mean()) if interior.any() else 0.0


def edge_length_for(v, f, faces):
    import numpy as np

    p = v[f]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    return float(np.sqrt(4.0 * area / (np.sqrt(3.0) * faces)))


def run_surfsynth(v, f, faces, mode):
    import surfsynth

    start = time.perf_counter()
    r = surfsynth.remesh(v, f, faces, two_colourable=mode)
    seconds = time.perf_counter() - start
    return seconds, r.vertices, r.faces, {"two_colourable": r.stats["two_colourable"], "runs": r.stats["attempts"]}


def run_gpytoolbox(v, f, faces):
    import gpytoolbox
    import numpy as np

    h = edge_length_for(v, f, faces)
    start = time.perf_counter()
    u, g = gpytoolbox.remesh_botsch(np.asarray(v, np.float64), np.asarray(f, np.int32), i=10, h=h)
    return time.perf_counter() - start, u, g, {}


def run_pymeshlab(v, f, faces):
    import pymeshlab

    h = edge_length_for(v, f, faces)
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    start = time.perf_counter()
    ms.meshing_isotropic_explicit_remeshing(iterations=10, targetlen=pymeshlab.PureValue(h))
    seconds = time.perf_counter() - start
    m = ms.current_mesh()
    return seconds, m.vertex_matrix(), m.face_matrix(), {}


def meshes(data, names):
    import numpy as np

    from meshio_lite import read_mesh
    from surface_fixtures import sphere, torus_chain

    out = {}
    if data:
        for name, file in (("spot", "spot_triangulated.obj"), ("bob", "bob_tri.obj")):
            path = os.path.join(data, "meshes", file)
            if os.path.exists(path):
                v, f = read_mesh(path)[:2]
                out[name] = (np.asarray(v, float), np.asarray(f, np.int64))
    out["sphere"] = sphere(6)
    out["torus chain g3"] = torus_chain(3)
    return {k: m for k, m in out.items() if not names or k in names}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.environ.get("SURFSYNTH_DATA"))
    parser.add_argument("--faces", type=int, nargs="+", default=[30000, 130000])
    parser.add_argument("--meshes", nargs="*", default=None)
    parser.add_argument("--json")
    args = parser.parse_args()
    bench_env.ensure(["gpytoolbox", "pymeshlab"], PEERS, "bench_remesh")
    import numpy as np

    rows = []
    methods = [("surfsynth off", lambda v, f, n: run_surfsynth(v, f, n, "off")),
               ("surfsynth auto", lambda v, f, n: run_surfsynth(v, f, n, "auto")),
               ("gpytoolbox remesh_botsch", run_gpytoolbox),
               ("pymeshlab isotropic", run_pymeshlab)]
    print("| mesh | target | remesher | seconds | faces | min angle | angle p1 | valence 6 | 2-colourable | runs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, (v, f) in meshes(args.data, args.meshes).items():
        for target in args.faces:
            for method, run in methods:
                seconds, u, g, extra = run(v, f, target)
                u, g = np.asarray(u, float), np.asarray(g, np.int64)
                a = angles_deg(u, g)
                row = {"mesh": name, "target": target, "remesher": method, "seconds": round(seconds, 2),
                       "faces": int(len(g)), "min_angle": round(float(a.min()), 1),
                       "angle_p1": round(float(np.percentile(a, 1)), 1), "valence6": round(valence6(u, g), 3), **extra}
                rows.append(row)
                colour = {True: "yes", False: "no"}.get(row.get("two_colourable"), "")
                print(f"| {name} | {target} | {method} | {row['seconds']} | {row['faces']} | {row['min_angle']} | "
                      f"{row['angle_p1']} | {row['valence6']} | {colour} | {row.get('runs', '')} |", flush=True)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(rows, out, indent=1)


if __name__ == "__main__":
    main()
