"""Fingerprints of the core's outputs on a fixed set of inputs, for refactors that must not change them.

Remeshes procedural meshes (and the meshes of a data folder, when given) in both two_colourable modes
at 2,000 and 8,000 faces, and synthesizes on a sphere, a flat square and an open cylinder (two boundary
loops) in every search mode, from a procedural sample. Prints one JSON object: name -> sha1 of the
result's arrays. Compare two runs with `--compare OLD.json`: exits 1 and lists the names that differ.

  PYTHONPATH=build/python /usr/bin/python3 scripts/measure/fingerprints.py [--meshes DIR] > after.json
  PYTHONPATH=build/python /usr/bin/python3 scripts/measure/fingerprints.py --compare before.json
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
import surface_fixtures  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402


def digest(*arrays):
    h = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def procedural_sample(size=64, seed=7):
    """Smoothed noise in three channels: structure at several scales, no data file needed."""
    rng = np.random.default_rng(seed)
    image = np.zeros((size, size, 3))
    for octave in (4, 8, 16, 32):
        coarse = rng.random((octave, octave, 3))
        reps = size // octave
        image += np.kron(coarse, np.ones((reps, reps, 1))) / octave ** 0.5
    image = (image - image.min()) / (image.max() - image.min())
    return (image * 255).astype(np.uint8)


def meshes(folder):
    found = {"sphere": surface_fixtures.sphere(4), "torus": surface_fixtures.torus(60, 24),
             "cylinder": surface_fixtures.cylinder(60, 30)}
    if folder and os.path.isdir(folder):
        for name in sorted(os.listdir(folder)):
            if name.endswith((".obj", ".off")):
                found[name] = read_mesh(os.path.join(folder, name))
    return found


def fingerprints(folder, continuation=None, start_patch_area=None):
    out = {}
    for name, (v, f) in meshes(folder).items():
        for mode in ("auto", "off"):
            for target in (2000, 8000):
                r = surfsynth.remesh(v, f, target, seed=1, two_colourable=mode)
                out[f"remesh/{name}/{mode}/{target}"] = digest(r.vertices, r.faces)
                if r.parity is not None:  # the 2-colouring, hashed apart (recorded since the parity rename)
                    out[f"remesh-parity/{name}/{mode}/{target}"] = digest(r.parity)
    sample = procedural_sample()
    sphere = surface_fixtures.sphere(3)
    cylinder = surface_fixtures.cylinder(40, 20)
    square_v, square_f, square_uv = surface_fixtures.flat_square(8)
    for search in ("fast", "exhaustive", "coherent"):
        runs = {"sphere": lambda **o: surfsynth.synthesize(*sphere, sample, levels=3, base_faces=200, **o),
                "cylinder": lambda **o: surfsynth.synthesize(*cylinder, sample, levels=3, base_faces=200, **o),
                "plane": lambda **o: surfsynth.synthesize_plane(sample, size=48, levels=3, **o),
                "square_uv": lambda **o: surfsynth.synthesize(
                    square_v, square_f, sample, levels=3, base_faces=128,
                    uv_target=(square_v, square_f, square_uv) if search == "coherent" else None, **o)}
        if search == "coherent":  # the sizes a scale and a sample width give (recorded since sizing moved to C++)
            runs["sphere_scale"] = lambda **o: surfsynth.synthesize(*sphere, sample, levels=3, scale=1.5, **o)
            runs["cylinder_width"] = lambda **o: surfsynth.synthesize(*cylinder, sample, levels=3, sample_width=0.9, **o)
        for name, run in runs.items():
            for sampling in ("penalized", "greedy"):
                extra = {}
                if search == "coherent":  # an earlier default's options, when asked for
                    if continuation:
                        extra["continuation"] = continuation
                    if start_patch_area is not None:
                        extra["start_patch_area"] = start_patch_area
                r = run(seed=3, search=search, sampling=sampling, threads=2, **extra)
                out[f"synthesize/{name}/{search}/{sampling}"] = digest(
                    r.vertices, r.faces, r.face_colors, r.source, r.rotation, r.source_coords)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--meshes", help="a folder of .obj / .off meshes to remesh too")
    parser.add_argument("--compare", help="a JSON file of an earlier run: report what differs")
    parser.add_argument("--continuation", help="the coherent runs' continuation (default: the package's default); "
                        "an earlier default reproduces the fingerprints recorded under it")
    parser.add_argument("--start-patch-area", type=float, default=None,
                        help="the coherent runs' start_patch_area (0: one random pick per face, the start "
                        "before start patches)")
    args = parser.parse_args()
    now = fingerprints(args.meshes, args.continuation, args.start_patch_area)
    if not args.compare:
        print(json.dumps(now, indent=1, sort_keys=True))
        return 0
    with open(args.compare) as handle:
        before = json.load(handle)
    common = before.keys() & now.keys()
    differ = sorted(k for k in common if before[k] != now[k])
    for key in differ:
        print(f"differs: {key}")
    for key in sorted(before.keys() - now.keys()):
        print(f"missing now: {key}")
    print(f"{len(common) - len(differ)} of {len(common)} fingerprints equal"
          + (f"; {len(now.keys() - before.keys())} new, not in {args.compare}" if now.keys() - before.keys() else ""))
    return 1 if differ or before.keys() - now.keys() else 0


if __name__ == "__main__":
    sys.exit(main())
