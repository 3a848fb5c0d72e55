#!/usr/bin/env python3
"""Messy input, one row per kind of defect: surfsynth's repair (repair_mesh, then remesh) beside
MeshFix (pymeshfix, Attene 2010, with its defaults: the largest component kept, holes filled), on the
same inputs (tests/support/messy_meshes.py and seeded spheres with flaps and wrong windings).

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/repair_table.py [--spheres 5] [--json OUT.json]

MeshFix is installed by the benchmarks' own setup step (scripts/common/bench_env.py; the core never uses
it). Prints a markdown table: faces in; surfsynth's faces out, its notes or error, and whether the
remesh of it went through; MeshFix's faces out and whether its output passes surfsynth's strict
check (closed or open, manifold and oriented)."""
import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import bench_env  # noqa: E402

PEERS = ["pymeshfix==0.17.1"]


def strict_ok(surfsynth, v, f):
    try:
        surfsynth.repair_mesh(v, f, repair=False)
        return "yes"
    except ValueError as e:
        return "no: " + str(e).split(":")[0][:60]


def row(surfsynth, pymeshfix, np, kind, v, f):
    out = {"kind": kind, "faces_in": len(f)}
    try:
        r = surfsynth.repair_mesh(v, f)
        out["surfsynth_faces"] = len(r.faces)
        out["surfsynth_note"] = "; ".join(r.notes) or "nothing to repair"
        try:
            surfsynth.remesh(v, f, target_faces=max(200, len(f)), two_colourable="off")
            out["surfsynth_remesh"] = "yes"
        except ValueError as e:
            out["surfsynth_remesh"] = "no: " + str(e)[:80]
    except ValueError as e:
        out["surfsynth_faces"] = 0
        out["surfsynth_note"] = "refused: " + str(e)
        out["surfsynth_remesh"] = "-"
    if not np.all(np.isfinite(v)):
        out["meshfix_faces"], out["meshfix_valid"] = 0, "not run (NaN coordinates)"
        return out
    fixed = meshfix_in_child(pymeshfix, np, v, f)
    if isinstance(fixed, str):
        out["meshfix_faces"], out["meshfix_valid"] = 0, fixed
    else:
        fv, ff = fixed
        out["meshfix_faces"] = len(ff)
        out["meshfix_valid"] = strict_ok(surfsynth, fv, ff) if len(ff) else "no faces left"
    return out


def meshfix_in_child(pymeshfix, np, v, f):
    """MeshFix's repair in a child process (it can crash on small or odd inputs): (points, faces), or
    a string that says what went wrong."""
    import multiprocessing

    def work(queue):
        try:
            fix = pymeshfix.MeshFix(np.asarray(v, float), np.asarray(f, np.int32))
            fix.repair()
            queue.put((np.asarray(fix.points), np.asarray(fix.faces)))
        except Exception as e:  # MeshFix raises its own types on what it cannot read
            queue.put(f"error: {e}"[:60])

    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=work, args=(queue,))
    child.start()
    child.join(120)
    if child.is_alive():
        child.kill()
        return "no answer in 120 s"
    return queue.get() if child.exitcode == 0 else f"crashed (exit code {child.exitcode})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spheres", type=int, default=5, help="seeded messy spheres to add (messy_meshes.messy_spheres)")
    parser.add_argument("--json")
    args = parser.parse_args()
    bench_env.ensure(["pymeshfix"], PEERS, "repair_table")
    import numpy as np
    import pymeshfix
    import surfsynth
    from messy_meshes import REFUSED, REPAIRED, messy_spheres

    cases = [(kind, make) for kind, make, *_ in REPAIRED + REFUSED]
    cases += [(f"sphere with flaps and wrong windings #{i}", (lambda m=m: m))
              for i, m in enumerate(messy_spheres(args.spheres, seed=1))]
    rows = [row(surfsynth, pymeshfix, np, kind, *make()) for kind, make in cases]
    print("| input | faces | surfsynth faces | surfsynth says | remeshed | MeshFix faces | MeshFix output valid |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['kind']} | {r['faces_in']} | {r['surfsynth_faces']} | {r['surfsynth_note']} | {r['surfsynth_remesh']} "
              f"| {r['meshfix_faces']} | {r['meshfix_valid']} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
