#!/usr/bin/env python3
"""What a material costs over a colour sample, measured side by side in one run: synthesis with the
material (base colour + height matched) against its base colour alone, and bake_material (every
map, normal map turned) against bake_texture (base colour) of the same result.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench/bench_material.py [--data DIR | --material DIR] [--size 1024]
        [--repeats 3]

Default material: DATA/materials/rock058, DATA given by --data DIR or $SURFSYNTH_DATA (compare_material's
procedural one without a data folder),
on scripts/surface_fixtures.uv_sphere at scale 3 with levels 4. Prints JSON: best-of-repeats seconds
and their ratios.
"""
import argparse
import json
import os
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from pebbles import procedural_material  # noqa: E402
import data_dir  # noqa: E402
from surface_fixtures import uv_sphere  # noqa: E402


def best(repeats, call):
    times, value = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        value = call()
        times.append(time.perf_counter() - t)
    return min(times), value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    data_dir.add_argument(parser)
    parser.add_argument("--material", default=None, help="a material folder (default: DATA/materials/rock058)")
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.material is None:
        materials = data_dir.folder(args.data, "materials")
        args.material = str(materials / "rock058") if materials is not None else None
    if args.material is not None and not os.path.isdir(args.material):
        raise SystemExit(f"bench_material: {args.material} is not a material folder")
    if args.material is None:
        print(data_dir.missing_note("a procedural material"), file=sys.stderr)
    source = args.material or procedural_material()
    material = surfsynth.load_material(source)
    vertices, faces, uvs = uv_sphere(64, 32)
    options = dict(levels=4, scale=3.0, seed=1, max_size=256)
    s_colour, colour = best(args.repeats, lambda: surfsynth.synthesize(vertices, faces, material.base_color, **options))
    s_material, result = best(args.repeats, lambda: surfsynth.synthesize(vertices, faces, material, **options))
    b_colour, _ = best(args.repeats, lambda: surfsynth.bake_texture(result, vertices, faces, uvs, size=args.size))
    b_material, baked = best(args.repeats, lambda: surfsynth.bake_material(result, vertices, faces, uvs, size=args.size))
    report = {
        "material": material.name, "maps": list(baked), "channels": sum(b.shape[2] for b in baked.values()),
        "finest_faces": len(result.faces), "sample_size": result.stats["sample_size"], "bake_size": args.size,
        "seconds": {"synthesize_base_colour": s_colour, "synthesize_material": s_material,
                    "bake_texture": b_colour, "bake_material": b_material},
        "ratios": {"synthesis_material_over_colour": s_material / s_colour,
                   "bake_material_over_texture": b_material / b_colour},
        "coherence": {"base_colour": colour.stats["coherence"], "material": result.stats["coherence"]},
    }
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
