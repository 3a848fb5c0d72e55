#!/usr/bin/env python3
"""How well sharp edges survive: remesh and subdivide crease-rich procedural solids and the meshes of a
data folder, and measure the crease stand-off of the finest level.

    feature_report.py [--data DIR] [--faces 2000 8000] [--levels 4] [--features auto off] [--meshes box ...]
                      [--seeds 0 1 2 3] [--json OUT.json]

The scanned meshes (bunny, camelhead, spot, bob) are read from DIR/meshes, DIR given by --data or
$SURFSYNTH_DATA; without a data folder they are skipped.

Stand-off: points sampled along the input's feature edges (dihedral angle above 40 degrees) and, for
the smooth parts, input vertices farther than two base edges from any feature edge; each one's
distance to the finest level, relative to the input's bounding-box diagonal (mean, 95th percentile,
max). Also the feature counts of the base (stats) and its shape apart: faces touching a feature
vertex and the others, whose angles and areas must meet the floors of a 2-colourable base ("floors")."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import surface_fixtures as fixtures  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402
import data_dir  # noqa: E402

PROCEDURAL = fixtures.CREASE
SHARED = ["stanford-bunny.obj", "camelhead.off", "spot_triangulated.obj", "bob_tri.obj"]


def import_surfsynth():
    build = os.environ.get("SURFSYNTH_PYTHONPATH", os.path.join(os.path.dirname(__file__), "..", "build", "python"))
    sys.path.insert(0, build)
    import surfsynth
    return surfsynth


def dihedral_edges(v, f, angle_deg=40.0):
    """Interior edges whose faces' normals differ by more than angle_deg: (E, 2) vertex pairs."""
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    half = np.stack([f, np.roll(f, -1, axis=1)], -1).reshape(-1, 2)
    face = np.repeat(np.arange(len(f)), 3)
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, face = key[order], face[order]
    same = (key[1:] == key[:-1]).all(axis=1)
    i = np.flatnonzero(same)
    cos = np.einsum("ij,ij->i", n[face[i]], n[face[i + 1]])
    return key[i][cos < np.cos(np.radians(angle_deg))]


def summary(d, diagonal):
    if len(d) == 0:
        return None
    r = np.asarray(d) / diagonal
    return {"mean": float(r.mean()), "p95": float(np.percentile(r, 95)), "max": float(r.max()), "count": int(len(r))}


def measure(ss, name, v, f, base_faces, levels, features, seed=0):
    diagonal = float(np.linalg.norm(v.max(0) - v.min(0)))
    start = time.perf_counter()
    view = ss.surface_hierarchy(v, f, levels=levels, base_faces=base_faces, seed=seed, features=features)
    seconds = time.perf_counter() - start
    base = view.remesh
    s = base.stats
    fine_v, fine_f = view.vertices(levels - 1), view.faces(levels - 1).astype(np.int64)
    edges = dihedral_edges(v, f)
    row = {"mesh": name, "base_faces": base_faces, "levels": levels, "features": features,
           "seed": seed, "seconds": round(seconds, 2), "face_count": s["face_count"], "two_colourable": s["two_colourable"],
           "genus": s["genus_out"], "topology_kept": (s["genus_in"], s["boundary_loops_in"], s["components_in"]) ==
           (s["genus_out"], s["boundary_loops_out"], s["components_out"]),
           "input_sharp_edges": int(len(edges))}
    for k in ("feature_edges_in", "feature_edges_out", "corners_in", "corners_out", "hausdorff_rel",
              "hausdorff_mean_rel", "valence6_fraction", "area_cv", "min_angle_deg", "angle_p1_deg"):
        row[k] = s[k]
    # Shape apart (the core's stats): base faces touching a feature vertex, and the rest.
    for k in ("smooth_min_angle_deg", "smooth_angle_p1_deg", "smooth_area_cv"):
        row[k] = s[k]
    for k in ("feature_min_angle_deg", "feature_angle_p1_deg"):
        row[k] = s[k] if s["feature_edges_out"] else None
    areas = 0.5 * np.linalg.norm(np.cross(*(base.vertices[base.faces[:, k]] - base.vertices[base.faces[:, 0]]
                                            for k in (1, 2))), axis=1)
    # The crease stand-off of the finest level.
    mean_edge = float(np.sqrt(4 * areas.sum() / (np.sqrt(3) * len(base.faces))))
    if len(edges):
        t = np.linspace(0, 1, 5)[:, None, None]
        crease_points = (v[edges[:, 0]][None] * (1 - t) + v[edges[:, 1]][None] * t).reshape(-1, 3)
        crease_d, _ = ss._core.closest_points(fine_v, fine_f, crease_points)
        to_line, _ = ss._core.closest_points(v, edges.astype(np.int64), v)
        smooth_points = v[to_line > 2 * mean_edge]
    else:
        crease_d, smooth_points = [], v
    smooth_d, _ = ss._core.closest_points(fine_v, fine_f, smooth_points) if len(smooth_points) else ([], None)
    row["crease_standoff"] = summary(crease_d, diagonal)
    row["smooth_standoff"] = summary(smooth_d, diagonal)
    if row["crease_standoff"] and row["smooth_standoff"] and row["smooth_standoff"]["mean"] > 1e-7:
        row["crease_over_smooth"] = row["crease_standoff"]["mean"] / max(row["smooth_standoff"]["mean"], 1e-12)
    return row


def meets_shape_floors(row):
    """The floors of a 2-colourable base, on the faces that touch no feature vertex."""
    return bool(row["two_colourable"] and row["smooth_min_angle_deg"] >= 20 and row["smooth_angle_p1_deg"] >= 32
                and row["smooth_area_cv"] <= 0.25 and row["valence6_fraction"] >= 0.7)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    data_dir.add_argument(ap)
    ap.add_argument("--faces", type=int, nargs="+", default=[2000, 8000])
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--features", nargs="+", default=["auto"], choices=["auto", "off", "edges"])
    ap.add_argument("--meshes", nargs="+", default=list(PROCEDURAL) + SHARED)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    meshes = data_dir.folder(args.data, "meshes")
    ss = import_surfsynth()
    rows = []
    print(f"{'mesh':24s} {'faces':>6s} {'mode':>4s} {'seed':>4s} {'F':>6s} {'2col':>4s} {'feat in/out':>11s} {'corn':>7s} "
          f"{'crease mean/p95/max %':>22s} {'smooth %':>8s} {'ratio':>5s} {'sm min/p1':>9s} {'sm cv':>5s} {'v6':>4s} "
          f"{'floors':>6s} {'ft min/p1':>9s} {'s':>5s}")
    for name in args.meshes:
        if name in PROCEDURAL:
            v, f = PROCEDURAL[name]()
        else:
            if meshes is None:
                print(f"{name}: {data_dir.missing_note('skipped')}")
                continue
            path = meshes / name
            if not path.exists():
                print(f"{name}: not found under {meshes}, skipped")
                continue
            v, f = read_mesh(path)
        for faces, mode, seed in ((n, m, k) for n in args.faces for m in args.features for k in args.seeds):
                r = measure(ss, name, np.asarray(v, float), np.asarray(f, np.int64), faces, args.levels, mode, seed)
                r["meets_shape_floors"] = meets_shape_floors(r)
                rows.append(r)
                c, sm = r["crease_standoff"], r["smooth_standoff"]
                crease = f"{100 * c['mean']:.3f}/{100 * c['p95']:.3f}/{100 * c['max']:.3f}" if c else "-"
                fmin = r["feature_min_angle_deg"]
                feat = f"{fmin:4.1f}/{r['feature_angle_p1_deg']:4.1f}" if fmin is not None else "-"
                print(f"{name:24s} {faces:6d} {mode:>4s} {seed:4d} {r['face_count']:6d} {str(r['two_colourable'])[0]:>4s} "
                      f"{r['feature_edges_in']:5d}/{r['feature_edges_out']:<5d} {r['corners_out']:3d}/{r['corners_in']:<3d} "
                      f"{crease:>22s} {100 * sm['mean']:8.3f} {r.get('crease_over_smooth', float('nan')):5.2f} "
                      f"{r['smooth_min_angle_deg']:4.1f}/{r['smooth_angle_p1_deg']:4.1f} {r['smooth_area_cv']:5.3f} "
                      f"{r['valence6_fraction']:4.2f} {'ok' if r['meets_shape_floors'] else 'MISS':>6s} {feat:>9s} "
                      f"{r['seconds']:5.1f}", flush=True)
    met = sum(r["meets_shape_floors"] for r in rows)
    print(f"shape floors away from the lines (min 20, 1st percentile 32, area CV 0.25, valence 6 0.7, "
          f"2-colourable) met in {met} of {len(rows)} runs")
    text = json.dumps(rows, indent=1)
    if args.json:
        with open(args.json, "w") as fh:
            fh.write(text)
    return rows


if __name__ == "__main__":
    main()
