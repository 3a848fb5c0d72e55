#!/usr/bin/env python3
"""Penalised versus greedy sampling on the same input: metrics as JSON and pictures to look at.

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/evaluate.py --sample S.png --plane --out DIR
        [--levels 4] [--max-size 64] [--plane-size N] [--seed 0]
        [--penalty "2.0:all" --penalty "1.25:all" --penalty "2.0:0,1" ...]
        (default: the library's default base and the paper's 2, both on every level)
    ... --mesh MESH.obj [--scale 3]   (a surface; the picture then shows the sample and the numbers)

Writes DIR/metrics.json and DIR/compare.png (the sample beside each plane result).
--sample bullseye uses a built-in concentric-rings sample (the paper's Figure 7 case).
Each --penalty is BASE:LEVELS (LEVELS "all" or a comma list); greedy always runs as the baseline.
"""
import argparse
import json
import pathlib
import sys

import numpy as np
from PIL import Image

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from picture_panels import captioned, draw_plane, side_by_side, stacked  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402

PANEL = 256


def bullseye(size=64, rings=6):
    """Concentric black and white rings: the paper's Figure 7 sample."""
    y, x = np.mgrid[0:size, 0:size] + 0.5 - size / 2
    r = np.hypot(x, y) / (size / 2)
    value = 0.5 + 0.5 * np.cos(2 * np.pi * rings * r)
    return np.repeat(value[:, :, None], 3, axis=2).astype(np.float32)


def parse_penalty(text, levels):
    """BASE:LEVELS, BASE a number or per-level numbers joined by '/' (e.g. 2/2/2/1.1)."""
    base, _, which = text.partition(":")
    lv = None if which in ("", "all") else [int(k) for k in which.split(",")]
    bases = [float(b) for b in base.split("/")]
    return (bases[0] if len(bases) == 1 else bases), lv


def label(sampling, base, lv):
    if sampling == "greedy":
        return "greedy"
    shown = f"{base:g}" if isinstance(base, float) else "/".join(f"{b:g}" for b in base)
    return f"penalized base {shown}, levels {'all' if lv is None else ','.join(map(str, lv))}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sample", required=True)
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--plane", action="store_true")
    where.add_argument("--mesh")
    ap.add_argument("--out", required=True)
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--max-size", type=int, default=64)
    ap.add_argument("--plane-size", type=int, default=None)
    ap.add_argument("--scale", type=float, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--penalty", action="append", default=None)
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    runs = [("greedy", 2.0, None)]
    for text in args.penalty or [f"{surfsynth.synthesis.DEFAULT_PENALTY_BASE:g}:all", "2.0:all"]:
        base, lv = parse_penalty(text, args.levels)
        runs.append(("penalized", base, lv))

    image = bullseye() if args.sample == "bullseye" else np.asarray(Image.open(args.sample))
    sample = surfsynth.analysis_pyramid(image, levels=args.levels, max_size=args.max_size)
    report = {"sample": str(args.sample), "sample_size": sample.size, "levels": args.levels,
              "notes": sample.notes, "runs": []}
    shown = draw_plane(sample.hierarchy.vertices(-1), sample.hierarchy.faces(-1), sample.grids[0].gaussian[-1],
                       sample.size, PANEL)
    panels = [captioned(shown, f"sample ({sample.size} px, as analysed)")]
    mesh = read_mesh(args.mesh) if args.mesh else None
    for sampling, base, lv in runs:
        common = dict(levels=args.levels, seed=args.seed, sampling=sampling, penalty_base=base, penalty_levels=lv,
                      max_size=args.max_size)
        if mesh is None:
            r = surfsynth.synthesize_plane(image, size=args.plane_size, **common)
        else:
            r = surfsynth.synthesize(mesh[0], mesh[1], image, scale=args.scale, **common)
        m = surfsynth.metrics.evaluate(r)
        name = label(sampling, base, lv)
        report["runs"].append({"name": name, "sampling": sampling, "penalty_base": base, "penalty_levels": lv,
                               "metrics": m, "seconds_total": r.stats["seconds_total"],
                               "finest_faces": r.stats["finest_faces"]})
        print(f"{name:40s} W1 {m['w1']:.4f}  energy {m['neighbourhood_energy']:.3f}  "
              f"bands {[round(x, 2) for x in m['band_energy_ratio']]}  coverage {m['coverage']:.2f}  "
              f"{r.stats['seconds_total']:.1f} s", file=sys.stderr)
        if mesh is None:
            size = r.stats["plane_size"]
            img = draw_plane(r.vertices, r.faces, r.face_colors, size, PANEL)
            panels.append(captioned(img, f"{name}: W1 {m['w1']:.3f} E {m['neighbourhood_energy']:.2f}"))
    greedy = report["runs"][0]["metrics"]
    for run in report["runs"][1:]:
        run["w1_over_greedy"] = run["metrics"]["w1"] / max(greedy["w1"], 1e-12)
        run["energy_over_greedy"] = run["metrics"]["neighbourhood_energy"] / max(greedy["neighbourhood_energy"], 1e-12)
    (out / "metrics.json").write_text(json.dumps(report, indent=2))
    rows = [side_by_side(panels[i:i + 4]) for i in range(0, len(panels), 4)]
    stacked(rows).save(out / "compare.png")
    print(json.dumps({r["name"]: {k: round(v, 3) for k, v in r.items() if k.endswith("greedy")}
                      for r in report["runs"][1:]}))


if __name__ == "__main__":
    main()
