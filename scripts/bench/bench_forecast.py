#!/usr/bin/env python3
"""The forecast beside the measured time: surfsynth.plan's seconds against synthesize() on meshes of
genus 0 and above at several base face counts (granite or a procedural sample, levels 3).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench/bench_forecast.py [--data DIR] [--base 4096 30000 130000]
        [--meshes spot bob "torus chain g4"]

Meshes: spot and bob from DIR/meshes when there (DIR from --data or $SURFSYNTH_DATA), the bunny as
"bunny", and always the procedural torus chain of genus 4 (about 9,700 faces, like a scan). Prints a
markdown table: forecast and measured seconds, their ratio, and the measured surface and sampling
stages; the forecast is met when the ratio lies within 1/1.5 .. 1.5.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
import data_dir  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402
from surface_fixtures import torus_chain  # noqa: E402

SHARED_MESHES = {"spot": "spot_triangulated.obj", "bob": "bob_tri.obj", "bunny": "stanford-bunny.obj"}


def sample(data):
    textures = data_dir.folder(data, "textures")
    if textures is not None and (textures / "granite.png").is_file():
        from PIL import Image
        return np.asarray(Image.open(textures / "granite.png").convert("RGB"))
    rng = np.random.default_rng(3)  # a smooth procedural stand-in of the same size
    noise = rng.random((128, 128, 3))
    for _ in range(3):
        noise = (noise + np.roll(noise, 1, 0) + np.roll(noise, 1, 1)) / 3
    return (noise * 255).astype(np.uint8)


def mesh(data, name):
    if name == "torus chain g4":
        return torus_chain(4, h=0.2)
    meshes = data_dir.folder(data, "meshes")
    if meshes is None or not (meshes / SHARED_MESHES[name]).is_file():
        return None
    return read_mesh(str(meshes / SHARED_MESHES[name]))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    data_dir.add_argument(parser)
    parser.add_argument("--base", type=int, nargs="+", default=[4096, 30000, 130000])
    parser.add_argument("--meshes", nargs="+", default=["spot", "bob", "torus chain g4"])
    args = parser.parse_args()
    image = sample(args.data)
    print("| mesh | input faces | base faces | forecast s | measured s | measured / forecast | surface s | sampling s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.meshes:
        m = mesh(args.data, name)
        if m is None:
            print(f"| {name} | (not in the data folder) | | | | | | |")
            continue
        v, f = m
        for base in args.base:
            planned = surfsynth.plan(v, f, image.shape[:2], levels=3, base_faces=base)
            t = time.perf_counter()
            r = surfsynth.synthesize(v, f, image, levels=3, base_faces=base, seed=0)
            wall = time.perf_counter() - t
            stages = r.stats["seconds_by_stage"]
            print(f"| {name} | {len(f)} | {base} | {planned['seconds']:.1f} | {wall:.1f} | {wall / planned['seconds']:.2f} "
                  f"| {stages['surface']:.1f} | {stages['sampling']:.1f} |", flush=True)


if __name__ == "__main__":
    main()
