#!/usr/bin/env python3
"""Every map of a material against its own sample map, on the flat protocol of the fidelity note
(docs/design.md, "The coherent search"), for a few height weights.

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/compare_material.py [--materials DIR...]
        [--weights 0,0.5,1,2,4] [--out out/compare_material]

Each material's maps are centre-cropped to a square and resampled to 128 x 128 together (so they
stay aligned); surfsynth synthesizes on the flat 1 x 1 square (levels 4, seed 1, scale 2 sqrt 2)
with the material as the sample, matching base colour plus height at each height weight, and
bake_material bakes every map at 256 x 256. The central 224 x 224 of each baked map is scored
against its sample map: W1, NN7r, copy fraction. The normal map is scored on its z channel (the
tilt, which does not turn with a copy's rotation; x and y do, so the rotation bank cannot score
them). Each score is also given over the map's floor: the same score between the sample map's own
halves (what the statistic varies by within the sample), so maps of different contrast compare;
the bar is every map's ratio within 1.2x of base colour's. Scores are means over --seeds.
Default materials: DATA/materials/*, DATA given by --data DIR or $SURFSYNTH_DATA (a procedural
material when no data folder is given).

Writes OUT/table.md, OUT/results.json and OUT/<material>.png (sample maps over the baked maps at
the default weight, 1:1); prints the table.
"""
import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np
from PIL import Image

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from surfsynth import image_metrics  # noqa: E402
from surfsynth.material import DEFAULT_HEIGHT_WEIGHT, _resample  # noqa: E402
from picture_panels import captioned, side_by_side, stacked  # noqa: E402
from pebbles import procedural_material  # noqa: E402
from surface_fixtures import flat_square  # noqa: E402

import data_dir  # noqa: E402

SAMPLE_SIZE = 128
OUTPUT_SIZE = 256


def log(message):
    print(f"compare_material: {message}", file=sys.stderr, flush=True)


def protocol_material(source):
    """The material with every map centre-cropped and resampled to SAMPLE_SIZE (aligned)."""
    material = surfsynth.load_material(source)
    maps = {}
    for name, pixels in material.maps.items():
        h, w = pixels.shape[:2]
        side = min(h, w)
        top, left = (h - side) // 2, (w - side) // 2
        crop = pixels[top:top + side, left:left + side]
        maps["normal_gl" if name == "normal" else name] = _resample(crop, SAMPLE_SIZE, SAMPLE_SIZE)
    return surfsynth.load_material(maps, name=material.name)


def scored(name, image):
    """What is scored of a map: the normal map's z (its tilt), every other map as it is."""
    return image[:, :, 2:3] if name == "normal" else image


def floors(material):
    """Each map's floor: the score its sample's own halves give each other (left against right and
    top against bottom, averaged): what the statistic varies by within the sample itself, so maps
    of different contrast and stationarity compare. W1 floors below 0.5 count as 0.5."""
    out = {}
    for name, pixels in material.maps.items():
        sample = scored(name, pixels)
        half = sample.shape[1] // 2
        pairs = ((sample[:, :half], sample[:, half:]), (sample[:half], sample[half:]))
        w1 = np.mean([image_metrics.w1_histogram(a, b) for a, b in pairs])
        nn = np.mean([image_metrics.nn7r(a, b, patches=2000, seed=0)[0] for a, b in pairs])
        out[name] = {"w1": max(float(w1), 0.5), "nn7r": max(float(nn), 0.5)}
    return out


def run(material, weight, seed):
    vertices, faces, uvs = flat_square()
    t0 = time.perf_counter()
    result = surfsynth.synthesize(vertices, faces, material, levels=4, seed=seed, scale=2 * math.sqrt(2),
                                  height_weight=weight)
    baked = surfsynth.bake_material(result, vertices, faces, uvs, size=OUTPUT_SIZE, margin=0)
    seconds = time.perf_counter() - t0
    scores = {}
    for name, image in baked.items():
        s = image_metrics.flat_protocol_scores(scored(name, image), scored(name, material.maps[name]))
        scores[name] = {"w1": s["w1"], "nn7r": s["nn7r"], "copy_fraction": s["copy_fraction"]}
    return baked, scores, {"seconds": seconds, "coherence": result.stats["coherence"],
                           "dropped_variance": (result.stats["material"] or {}).get("appearance_dropped_variance")}


def picture(material, baked, title):
    def tile(image):
        a = np.asarray(image, dtype=np.float32)
        if a.shape[2] == 1:
            a = np.repeat(a, 3, axis=2)
        return Image.fromarray(np.clip(np.rint(a * 255), 0, 255).astype(np.uint8))

    samples = [captioned(tile(material.maps[n]), f"sample {n}") for n in baked]
    outputs = [captioned(tile(baked[n]), f"baked {n}") for n in baked]
    return captioned(stacked([side_by_side(samples), side_by_side(outputs)]), title)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    data_dir.add_argument(parser)
    parser.add_argument("--materials", nargs="*", help="material folders (default: DATA/materials/*)")
    parser.add_argument("--weights", default="0,0.5,1,2,4", help="height weights to compare")
    parser.add_argument("--seeds", default="1", help="seeds to average over, e.g. 1,2,3")
    parser.add_argument("--out", default="out/compare_material")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    weights = [float(w) for w in args.weights.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    if args.materials:
        sources = [(pathlib.Path(m).name, m) for m in args.materials]
    elif (materials := data_dir.folder(args.data, "materials")) is not None and materials.is_dir():
        sources = [(p.name, str(p)) for p in sorted(materials.iterdir()) if p.is_dir()]
    else:
        log(data_dir.missing_note("a procedural material") if materials is None
            else f"{materials} is absent: a procedural material")
        sources = [("procedural", procedural_material())]
    results, lines = {}, ["| material | weight | map | W1 | NN7r | copy | W1 / floor | NN7r / floor | "
                          "within 1.2x of base colour's |", "|---|---|---|---|---|---|---|---|---|"]
    for label, source in sources:
        material = protocol_material(source)
        floor = floors(material)
        results[label] = {"floors": floor, "runs": {}}
        for weight in weights:
            log(f"{label}: height weight {weight:g}, seeds {args.seeds}")
            runs = [run(material, weight, seed) for seed in seeds]
            baked = runs[0][0]
            scores = {name: {key: float(np.mean([r[1][name][key] for r in runs])) for key in runs[0][1][name]}
                      for name in runs[0][1]}
            base = scores["base_color"]
            base_ratio = (base["w1"] / floor["base_color"]["w1"], base["nn7r"] / floor["base_color"]["nn7r"])
            results[label]["runs"][str(weight)] = {"scores": scores, "per_seed": [r[2] for r in runs]}
            for name, s in scores.items():
                ratio = (s["w1"] / floor[name]["w1"], s["nn7r"] / floor[name]["nn7r"])
                within = ratio[0] <= 1.2 * base_ratio[0] and ratio[1] <= 1.2 * base_ratio[1]
                s.update(w1_over_floor=ratio[0], nn7r_over_floor=ratio[1], within_base_colour=within)
                lines.append(f"| {label} | {weight:g} | {name} | {s['w1']:.2f} | {s['nn7r']:.2f} | "
                             f"{s['copy_fraction']:.2f} | {ratio[0]:.2f} | {ratio[1]:.2f} | "
                             f"{'yes' if within else 'no'} |")
            if weight == DEFAULT_HEIGHT_WEIGHT or weight == weights[-1] and DEFAULT_HEIGHT_WEIGHT not in weights:
                picture(material, baked, f"{label}, height weight {weight:g}: samples (top), bakes (bottom), 1:1") \
                    .save(out / f"{label}.png")
    (out / "table.md").write_text("\n".join(lines) + "\n")
    (out / "results.json").write_text(json.dumps(results, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
