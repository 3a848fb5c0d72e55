#!/usr/bin/env python3
"""Benchmark of the whole pipeline and of the fast exact search (not a test): prints one JSON object.

    /usr/bin/python3 scripts/bench/bench.py [--large | --huge] [--search coherent|fast|exhaustive] [--threads N]
                                      [--data DIR | --sample PATH] [--sample-size 128] [--queries 2000] [--levels 4]
                                      [--compare-threads]

Standard case: the granite sample (DIR/textures/granite.png, DIR given by --data or $SURFSYNTH_DATA;
smoothed noise without a data folder) at 128 x 128, K = 4, a sphere with 4,096 base faces (262,144 finest
faces), the default search (coherent); --large: 16,384 base faces (1,048,576 finest); --huge: the same
base with K = 5 (4,194,304 finest faces) from a 512 x 512 sample. Reports the seconds of each stage and in total,
the peak resident memory, and, measured side by side in one run on the same fixed set of finest-level
queries (same synthesis state and counts, single thread), the exhaustive scan's time over the fast
search's with a check that every selection is identical. --compare-threads runs the whole pipeline
again on one thread in the same process and reports the one-thread time over the main run's.
"""
import argparse
import json
import pathlib
import resource
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from surfsynth import _core  # noqa: E402
from surface_fixtures import sphere  # noqa: E402
import data_dir  # noqa: E402


def load_sample(path, size, data=None):
    from PIL import Image

    if path is None:
        textures = data_dir.folder(data, "textures")
        if textures is not None:
            path = textures / "granite.png"
            if not path.is_file():
                raise SystemExit(f"bench: {path} is not there; pass --sample PATH or another --data DIR")
    if path is None:  # no data folder: smoothed noise stands in
        rng = np.random.default_rng(0)
        img = rng.random((size, size, 3)).astype(np.float32)
        for _ in range(2):
            img = (img + np.roll(img, 1, 0) + np.roll(img, 1, 1)) / 3
        return img, "procedural noise (no data folder)"
    img = np.asarray(Image.open(path).convert("RGB"))
    if img.shape[0] != size or img.shape[1] != size:
        img = np.asarray(Image.fromarray(img).resize((size, size), Image.LANCZOS))
    return img, str(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    size = ap.add_mutually_exclusive_group()
    size.add_argument("--large", action="store_true", help="1,048,576 finest faces instead of 262,144")
    size.add_argument("--huge", action="store_true", help="4,194,304 finest faces from a 512 px sample")
    ap.add_argument("--search", default=surfsynth.synthesis.DEFAULT_SEARCH, choices=surfsynth.synthesis.SEARCH_MODES)
    ap.add_argument("--threads", type=int, default=None, help="threads for the pipeline (default: all cores)")
    data_dir.add_argument(ap)
    ap.add_argument("--sample", default=None, help="sample image (default: DIR/textures/granite.png)")
    ap.add_argument("--sample-size", type=int, default=None, help="sample side (default 128, --huge 512)")
    ap.add_argument("--levels", type=int, default=None, help="pyramid levels (default 4, --huge 5)")
    ap.add_argument("--queries", type=int, default=2000, help="finest-level queries compared (0: skip)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--compare-threads", action="store_true",
                    help="also run on one thread and report seconds_one_thread / seconds_total")
    args = ap.parse_args(argv)
    if args.sample_size is None:
        args.sample_size = 512 if args.huge else 128

    image, sample_name = load_sample(args.sample, args.sample_size, args.data)
    # --huge: a 512 px sample spans one more octave, so five levels over the --large base.
    case_levels = 5 if args.huge else 4
    if args.levels is None:
        args.levels = case_levels
    base_faces = (16384 if args.huge or args.large else 4096) * 4 ** (case_levels - args.levels)
    vertices, faces = sphere(5)  # 8,192 faces: remeshed to the base anyway
    case = "huge" if args.huge else "large" if args.large else "standard"
    out = {"case": case, "search": args.search, "sample": sample_name, "sample_size": args.sample_size,
           "levels": args.levels, "base_faces": base_faces, "threads": args.threads or "all"}

    t0 = time.perf_counter()
    result = surfsynth.synthesize(vertices, faces, image, levels=args.levels, base_faces=base_faces, seed=args.seed,
                                  threads=args.threads, max_size=args.sample_size, search=args.search)
    total = time.perf_counter() - t0
    st = result.stats
    out.update(finest_faces=st["finest_faces"], seconds_total=round(total, 3),
               estimate_seconds=st["estimate"]["seconds"], estimate_mb=st["estimate"]["memory_mb"],
               measured_over_estimated=round(total / max(st["estimate"]["seconds"], 1e-9), 2),
               seconds_by_stage={k: round(v, 3) for k, v in st["seconds_by_stage"].items()},
               seconds_by_level=[round(x, 3) for x in st["seconds_by_level"]], candidates=st["candidates"],
               upsample_mode=st["upsample_mode"], coherence=round(st["coherence"], 3),
               search={k: st[k] for k in ("coarse_evaluations", "fine_evaluations", "exact_evaluations",
                                          "recomputed_queries", "wildcard_queries", "wildcard_exhaustive")},
               remesh={k: st["remesh"][k] for k in ("valence6_fraction", "min_angle_deg", "area_cv", "two_colourable")})

    if args.queries > 0:
        # Same surface, same sample, same seed, the coarser levels by the fast search; then both
        # searches answer each of the first `queries` finest visits on the very same state.
        analysis = result.analysis
        options = surfsynth.synthesis_options(seed=args.seed, sampling="penalized", penalty_base=st["penalty_base"],
                                              threads=1, levels=st["levels"])
        options.penalty_levels = st["penalty_levels"]
        cmp = _core.compare_searches(result.hierarchy.native, analysis.native, options, args.queries)
        out.update(queries_compared=cmp["queries"], identical_selections=cmp["identical"] == cmp["queries"],
                   identical_count=cmp["identical"], wildcard_queries=cmp["wildcard_queries"],
                   seconds_exhaustive=round(cmp["seconds_exhaustive"], 3), seconds_fast=round(cmp["seconds_fast"], 3),
                   ratio_exhaustive_over_fast=round(cmp["seconds_exhaustive"] / max(cmp["seconds_fast"], 1e-12), 2),
                   comparison_threads=1)
    out["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    if args.compare_threads:
        t0 = time.perf_counter()
        single = surfsynth.synthesize(vertices, faces, image, levels=args.levels, base_faces=base_faces,
                                      seed=args.seed, threads=1, max_size=args.sample_size, search=args.search)
        one = time.perf_counter() - t0
        out.update(seconds_one_thread=round(one, 3),
                   seconds_by_stage_one_thread={k: round(v, 3) for k, v in single.stats["seconds_by_stage"].items()},
                   ratio_one_thread_over_main=round(one / total, 2),
                   identical_across_threads=bool(np.array_equal(single.face_colors, result.face_colors)))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
