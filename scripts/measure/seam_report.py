#!/usr/bin/env python3
"""Where the flat protocol's NN7r is lost: the scored 7 x 7 windows grouped by how many copied patches
they cover (a patch: faces whose source coordinates continue across every shared edge), with each
group's share, mean distance and contribution to the mean. Windows inside one patch are exact copies;
the cuts between patches are what NN7r charges.

    PYTHONPATH=build/python /usr/bin/python3 scripts/measure/seam_report.py [--data DIR | --sample S.png]
        [--continuation framed] [--seam-band B]

The sample is prepared, synthesized and baked as scripts/measure/compare_2d.py does (granite by default).
Prints a table and writes nothing.
"""
import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
import surfsynth  # noqa: E402
from surfsynth import image_metrics as im  # noqa: E402
import compare_2d  # noqa: E402
import data_dir  # noqa: E402
from surface_fixtures import flat_square  # noqa: E402
from copy_patches import patch_labels  # noqa: E402


def texel_labels(vertices, faces, labels, size):
    """The patch label of each texel of a size x size bake of the unit square (row 0 at y = 1)."""
    xy = vertices[:, :2]
    tri = xy[faces]
    out = -np.ones((size, size), np.int64)
    lo = np.floor(tri.min(axis=1) * size).astype(int)
    for dy in range(-1, 3):
        for dx in range(-1, 3):
            cx, cy = lo[:, 0] + dx, lo[:, 1] + dy
            px, py = (cx + 0.5) / size, (cy + 0.5) / size
            a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
            w = [(q[:, 0] - p[:, 0]) * (py - p[:, 1]) - (q[:, 1] - p[:, 1]) * (px - p[:, 0])
                 for p, q in ((b, c), (c, a), (a, b))]
            inside = ((w[0] >= 0) & (w[1] >= 0) & (w[2] >= 0)) | ((w[0] <= 0) & (w[1] <= 0) & (w[2] <= 0))
            inside &= (cx >= 0) & (cx < size) & (cy >= 0) & (cy < size)
            k = np.nonzero(inside)[0]
            out[size - 1 - cy[k], cx[k]] = labels[k]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    data_dir.add_argument(ap)
    ap.add_argument("--sample", help="an image file (default: DATA/textures/granite.png)")
    ap.add_argument("--continuation", default=None, help="the coherent search's continuation (default: the package's)")
    ap.add_argument("--seam-band", type=float, default=None, help="the bake's seam band (default: the package's)")
    args = ap.parse_args(argv)
    if args.sample:
        path = pathlib.Path(args.sample)
        sample = compare_2d.prepare_sample(path)
    else:
        textures = data_dir.folder(args.data, "textures")
        path = textures / "granite.png" if textures else None
        if path is None or not path.is_file():
            print(data_dir.missing_note("using compare_2d's procedural sample"), file=sys.stderr)
            path, sample = pathlib.Path("procedural"), compare_2d.procedural_sample()
        else:
            sample = compare_2d.prepare_sample(path)
    v, f, uv = flat_square()
    extra = {"continuation": args.continuation} if args.continuation else {}
    r = surfsynth.synthesize(v, f, sample, levels=4, seed=1, scale=2 * math.sqrt(2), uv_target=(v, f, uv), **extra)
    bake = {"seam_band": args.seam_band} if args.seam_band is not None else {}
    size = compare_2d.OUTPUT_SIZE
    b = surfsynth.bake_texture(r, v, f, uv, size=size, margin=0, mode="sample", **bake)
    labels = texel_labels(np.asarray(r.vertices), np.asarray(r.faces),
                          patch_labels(np.asarray(r.faces), np.asarray(r.source_coords)), size)
    crop = im.PROTOCOL_CROP
    start = (size - crop) // 2
    out = im.as_rgb255(im.central_crop(np.asarray(b.image)), "output")
    cut = labels[start:start + crop, start:start + crop]
    # The windows nn7r scores, and the distance of each to the rotation bank (as nn7r computes it).
    rows = crop - im.PATCH + 1
    picks = np.random.default_rng(0).choice(rows * rows, size=2000, replace=False)
    bank = np.concatenate([im._patches(x) for x in im.rotation_bank(im.as_rgb255(sample, "sample"))]).astype(np.float32)
    windows = np.lib.stride_tricks.sliding_window_view(out, (im.PATCH, im.PATCH), axis=(0, 1))
    q = windows[picks // rows, picks % rows].reshape(len(picks), -1).astype(np.float32)
    norms = np.einsum("ij,ij->i", bank, bank)
    rms = np.empty(len(picks))
    for s in range(0, len(picks), 250):
        nearest = (norms[:, None] - 2 * bank @ q[s:s + 250].T).argmin(axis=0)
        rms[s:s + 250] = np.sqrt(np.mean((q[s:s + 250] - bank[nearest]) ** 2, axis=1))
    label_windows = np.lib.stride_tricks.sliding_window_view(cut, (im.PATCH, im.PATCH))
    covered = np.array([len(np.unique(w)) for w in label_windows[picks // rows, picks % rows].reshape(len(picks), -1)])
    print(f"{path.name}, continuation {r.stats['coherent_options']['continuation']}: NN7r {rms.mean():.2f}, "
          f"copy fraction {np.mean(rms < im.COPY_THRESHOLD):.2f}")
    print("| patches in the window | share | mean NN7r | copy fraction | contribution |")
    print("|---|---|---|---|---|")
    for k in range(1, 7):
        m = covered == k if k < 6 else covered >= 6
        if m.any():
            print(f"| {k if k < 6 else '6+'} | {m.mean():.3f} | {rms[m].mean():.2f} | {np.mean(rms[m] < im.COPY_THRESHOLD):.2f} "
                  f"| {rms[m].sum() / len(rms):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
