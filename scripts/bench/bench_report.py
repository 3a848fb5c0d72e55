#!/usr/bin/env python3
"""What the CLI's report costs: surfsynth.metrics.evaluate beside the synthesis it scores, and each
measure's share (issue 27: at most 5% of synthesis time).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench/bench_report.py [--data DIR] [--levels 3] [--scale 3]

The case of the issue: the procedural torus chain of genus 4 (about 9,700 faces, like a scan) with
the rock058 material from DIR/materials when there (DIR from --data or $SURFSYNTH_DATA), else a
procedural 512 px sample (the report's cost grows with the sample: the best match searches all of
its finest neighbourhoods). Prints a markdown table of seconds and shares of the synthesis.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from surfsynth import metrics  # noqa: E402
import data_dir  # noqa: E402
from surface_fixtures import torus_chain  # noqa: E402


def sample(data):
    materials = data_dir.folder(data, "materials")
    if materials is not None and (materials / "rock058").is_dir():
        return "rock058", surfsynth.load_material(str(materials / "rock058"))
    rng = np.random.default_rng(3)  # a smooth procedural stand-in of the material's size
    noise = rng.random((512, 512, 3))
    for _ in range(3):
        noise = (noise + np.roll(noise, 1, 0) + np.roll(noise, 1, 1)) / 3
    return "procedural 512 px", (noise * 255).astype(np.uint8)


def timed(function, *args):
    t = time.perf_counter()
    out = function(*args)
    return out, time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    data_dir.add_argument(ap)
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--scale", type=float, default=3.0)
    args = ap.parse_args()
    name, image = sample(args.data)
    vertices, faces = torus_chain(4, h=0.2)
    result, synthesis = timed(lambda: surfsynth.synthesize(vertices, faces, image, levels=args.levels,
                                                           scale=args.scale, seed=0))
    analysis = result.analysis
    rows = []
    _, w1 = timed(metrics.first_order_distance, result, analysis)
    rows.append(("W1", w1))
    (_, candidates), energy = timed(metrics._neighbourhood_energy_and_candidates, result, analysis)
    rows.append(("neighbourhood energy (best match of 2,000 faces)", energy))
    _, bands = timed(metrics.band_energy_ratio, result, analysis)
    rows.append(("band energies", bands))
    _, cover = timed(metrics.coverage, result, analysis, candidates)
    rows.append(("coverage", cover))
    _, whole = timed(metrics.evaluate, result)
    print(f"{len(faces):,} input faces (genus 4), {name}, levels {args.levels}, scale {args.scale:g}: "
          f"{result.hierarchy.face_counts[-1]:,} finest faces, synthesis {synthesis:.1f} s\n")
    print("| measure | seconds | share of synthesis |")
    print("|---|---|---|")
    for label, seconds in rows + [("metrics.evaluate, all of them", whole)]:
        print(f"| {label} | {seconds:.2f} | {100 * seconds / synthesis:.1f}% |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
