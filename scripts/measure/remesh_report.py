#!/usr/bin/env python3
"""Measures the remesher against the targets of docs/design.md ("Remeshing calibration") on the meshes
of a data folder and on procedural surfaces.

    remesh_report.py [--data DIR] [--faces 2000 8000] [--modes off auto] [--json OUT.json] [--seed 0]

The scanned meshes (bunny, camelhead, spot, bob) are read from DIR/meshes, DIR given by --data or
$SURFSYNTH_DATA; without a data folder only the procedural surfaces are measured.

Prints one table row per mesh, face count and mode, plus a JSON list (to --json or stdout's end), and
the time to remesh the 70k-face bunny to 4,000 faces."""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
from meshio_lite import read_mesh  # noqa: E402
from surface_fixtures import PROCEDURAL  # noqa: E402
import data_dir  # noqa: E402

SHARED = ["stanford-bunny.obj", "camelhead.off", "spot_triangulated.obj", "bob_tri.obj"]


def targets_met(row):
    """Which remeshing targets (docs/design.md) this run meets (None where a target does not apply)."""
    s, n = row, row["target"]
    met = {
        "topology": (s["genus_in"], s["boundary_loops_in"], s["components_in"]) ==
                    (s["genus_out"], s["boundary_loops_out"], s["components_out"]),
        "count": abs(s["face_count"] / n - 1) <= 0.10,
        "hausdorff": (s["hausdorff_mean_rel"] <= 0.002 and s["hausdorff_rel"] <= 0.02) if n >= 8000 else None,
    }
    if row["mode"] == "off":
        met["quality"] = s["valence6_fraction"] >= 0.78 and s["min_angle_deg"] >= 30 and s["area_cv"] <= 0.2
    else:
        genus0 = s["genus_in"] == 0
        met["two_colourable"] = s["two_colourable"] if genus0 else None
        met["quality"] = (s["min_angle_deg"] >= 20 and s["angle_p1_deg"] >= 32 and s["area_cv"] <= 0.25 and
                          s["valence6_fraction"] >= 0.70) if s["two_colourable"] else None
    return met


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    data_dir.add_argument(ap)
    ap.add_argument("--faces", type=int, nargs="+", default=[2000, 8000])
    ap.add_argument("--modes", nargs="+", default=["off", "auto"])
    ap.add_argument("--meshes", nargs="+", default=None, help="names (file names under DIR/meshes or sphere/torus/cylinder)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    ap.add_argument("--tuning", nargs="*", default=[], metavar="KEY=VALUE",
                    help="remesher knobs, e.g. refine_steps=1 attempts=8")
    args = ap.parse_args(argv)
    meshes = data_dir.folder(args.data, "meshes")
    import surfsynth.surface as surface

    tuning = {k: (float(x) if "." in x else int(x)) for k, x in (t.split("=", 1) for t in args.tuning)}
    if meshes is None:
        print(data_dir.missing_note("only the procedural surfaces"), file=sys.stderr)
    wanted = [n for n in args.meshes or [] if n not in PROCEDURAL]
    if wanted and meshes is None:
        raise SystemExit(f"remesh_report: {', '.join(wanted)} need a data folder: pass --data DIR or set $SURFSYNTH_DATA")
    found = [n for n in SHARED if meshes is not None and (meshes / n).exists()]
    names = args.meshes or found + list(PROCEDURAL)
    rows = []
    head = (f"{'mesh':22s} {'target':>6s} {'mode':4s} {'faces':>6s} {'topo':4s} {'2col':4s} {'val6':>5s} {'min':>5s} "
            f"{'p1':>5s} {'cv':>5s} {'haus%':>6s} {'mean%':>6s} {'sec':>5s}  valences / unmet")
    print(head)
    for name in names:
        v, f = PROCEDURAL[name]() if name in PROCEDURAL else read_mesh(str(meshes / name))
        for n in args.faces:
            for mode in args.modes:
                r = surface.remesh(v, f, n, seed=args.seed, two_colourable=mode, tuning=tuning)
                s = dict(r.stats)
                row = dict(mesh=name, target=n, mode=mode, **s, notes=r.notes)
                row["met"] = targets_met(row)
                rows.append(row)
                hist = {k: c for k, c in enumerate(s["valence_interior"]) if c}
                unmet = [k for k, ok in row["met"].items() if ok is False]
                topo = "ok" if row["met"]["topology"] else "NO"
                print(f"{name:22s} {n:6d} {mode:4s} {s['face_count']:6d} {topo:4s} {str(s['two_colourable'])[0]:4s} "
                      f"{100 * s['valence6_fraction']:5.1f} {s['min_angle_deg']:5.1f} {s['angle_p1_deg']:5.1f} "
                      f"{s['area_cv']:5.3f} {100 * s['hausdorff_rel']:6.2f} {100 * s['hausdorff_mean_rel']:6.3f} "
                      f"{s['seconds']:5.2f}  {hist} {'unmet: ' + ','.join(unmet) if unmet else ''}", flush=True)
    bunny = meshes / "stanford-bunny.obj" if meshes is not None else None
    timing = None
    if bunny is not None and bunny.exists():
        v, f = read_mesh(str(bunny))
        t = time.perf_counter()
        r = surface.remesh(v, f, 4000, seed=args.seed)
        timing = dict(input_faces=int(len(f)), target=4000, faces=int(len(r.faces)), seconds=time.perf_counter() - t,
                      two_colourable=r.stats["two_colourable"])
        print(f"bunny {len(f)} faces -> {len(r.faces)} faces (auto): {timing['seconds']:.2f} s")
    report = dict(rows=rows, bunny_70k_to_4000=timing)
    text = json.dumps(report, indent=1, default=str)
    if args.json:
        with open(args.json, "w") as fh:
            fh.write(text)
    else:
        print(text)


if __name__ == "__main__":
    main()
