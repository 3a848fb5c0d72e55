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
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surface_fixtures as fixtures  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402
import data_dir  # noqa: E402
from crease_measures import measure  # noqa: E402

PROCEDURAL = fixtures.CREASE
SHARED = ["stanford-bunny.obj", "camelhead.off", "spot_triangulated.obj", "bob_tri.obj"]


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
    import surfsynth as ss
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
