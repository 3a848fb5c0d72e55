#!/usr/bin/env python3
"""Draws the Gaussian and Laplacian pyramids of both analysis grids as coloured triangles, as the
paper's Figure 4, so a person can look at them.

    PYTHONPATH=build/python /usr/bin/python3 scripts/pictures/show_pyramid.py SAMPLE.png OUT.png [--levels 4]
"""
import argparse
import pathlib
import sys

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402

PANEL = 256
LABEL = 18


def to_bytes(values):
    return np.clip(np.rint(np.asarray(values) * 255), 0, 255).astype(np.uint8)


def draw_level(hierarchy, k, values, size):
    """Paints each face of level k with its value; the plane point (x, y) is pixel (x, m - y)."""
    img = Image.new("RGB", (PANEL, PANEL), (40, 40, 40))
    draw = ImageDraw.Draw(img)
    verts = hierarchy.vertices(k)[:, :2] * (PANEL / size)
    verts[:, 1] = PANEL - verts[:, 1]
    colours = to_bytes(values)
    for face, c in zip(hierarchy.faces(k), colours):
        draw.polygon([tuple(verts[v]) for v in face], fill=tuple(int(x) for x in c))
    return img


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sample")
    ap.add_argument("out")
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--max-size", type=int, default=128)
    ap.add_argument("--upsample", default="paper", choices=["paper", "centre"])
    args = ap.parse_args(argv)

    pyr = surfsynth.analysis_pyramid(args.sample, levels=args.levels, max_size=args.max_size, upsample=args.upsample)
    h = pyr.hierarchy
    columns = ["grid 0: Gaussian", "grid 0: Laplacian", "grid 90: Gaussian", "grid 90: Laplacian"]
    sheet = Image.new("RGB", (PANEL * len(columns), (PANEL + LABEL) * h.levels + LABEL), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for c, title in enumerate(columns):
        draw.text((c * PANEL + 6, 3), title, fill=(0, 0, 0))
    for row, k in enumerate(reversed(range(h.levels))):  # finest on top, as in Figure 4
        y = LABEL + row * (PANEL + LABEL)
        draw.text((6, y + 2), f"level {k}: {h.face_counts[k]} faces", fill=(0, 0, 0))
        for gi, g in enumerate(pyr.grids):
            sheet.paste(draw_level(h, k, g.gaussian[k], pyr.size), (2 * gi * PANEL, y + LABEL))
            if g.laplacian[k] is not None:
                lap = g.laplacian[k]
                gain = 0.5 / max(float(np.abs(lap).max()), 1e-6)
                sheet.paste(draw_level(h, k, 0.5 + gain * lap, pyr.size), ((2 * gi + 1) * PANEL, y + LABEL))
    sheet.save(args.out)
    print(f"wrote {args.out}: sample {pyr.size} px, levels {h.face_counts}; notes: {pyr.notes}")


if __name__ == "__main__":
    main()
