"""Fidelity of a synthesized *image* to its sample, in pixels (the flat protocol of
docs/design.md, "The coherent search"). Pure numpy: it scores any image, surfsynth's bake or a
2-D peer's output alike. All values are in 0..255 units.

- w1_histogram: per-channel Wasserstein-1 between 256-bin histograms, mean over R, G, B.
- nn7r / copy fraction: RMS distance of random output 7 x 7 patches to their nearest patch of the
  sample's rotation bank (the orientations surfsynth can legitimately copy), and the share below 2.
- pixel_band_energies: Laplacian-pyramid band energies of the output over the sample's.
- nn7r_by_scale: NN7r with the output and the sample box-downsampled alike by 1, 2 and 4.
- repetition_entropy: how evenly the output's nearest sample windows cover the sample (8 x 8 cells,
  normalised Shannon entropy; 1 = evenly).
- flat_protocol_scores: all of them on the central 224 x 224 of a 256 x 256 output.

Unlike surfsynth.metrics (which scores face colours on the hierarchies), nothing here needs the core.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

PATCH = 7
COPY_THRESHOLD = 2.0  # NN7r below this (0..255 units) counts as a copied patch
BANK_ANGLES = (0, 90, 120, 210, 240, 330)  # 0/120/240 on the 0 and 90 degree grids
PROTOCOL_CROP = 224


def as_rgb255(image, name="image"):
    """H x W (grey), H x W x 1..4 -> H x W x 3 float64 in 0..255. uint8 is taken as is, floats are
    taken to be in [0, 1]; grey is promoted to RGB and alpha dropped."""
    a = np.asarray(image)
    if a.dtype == object or a.dtype.kind not in "uif":
        raise TypeError(f"{name} must hold numbers (uint8 or float in [0, 1]), got dtype {a.dtype}")
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or not 1 <= a.shape[2] <= 4 or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"{name} must be a non-empty H x W or H x W x C array (C = 1..4), got shape {a.shape}")
    if a.dtype == np.uint8:
        out = a.astype(np.float64)
    elif a.dtype.kind == "f":
        out = a.astype(np.float64) * 255.0
    else:
        raise TypeError(f"{name}: integer dtype {a.dtype} is ambiguous here, use uint8 or float in [0, 1]")
    channels = out.shape[2]
    if channels <= 2:  # grey or grey + alpha
        out = np.repeat(out[:, :, :1], 3, axis=2)
    return np.ascontiguousarray(out[:, :, :3])


def w1_histogram(output, sample):
    """Mean over R, G, B of the Wasserstein-1 distance between the 256-bin value histograms of
    `output` and `sample` (any sizes): the sum over bins of |CDF_out - CDF_sample|, in 0..255 units."""
    a = np.clip(np.rint(as_rgb255(output, "output")), 0, 255).astype(np.int64)
    b = np.clip(np.rint(as_rgb255(sample, "sample")), 0, 255).astype(np.int64)
    per_channel = []
    for c in range(3):
        ca = np.cumsum(np.bincount(a[:, :, c].ravel(), minlength=256)) / a[:, :, c].size
        cb = np.cumsum(np.bincount(b[:, :, c].ravel(), minlength=256)) / b[:, :, c].size
        per_channel.append(float(np.sum(np.abs(ca - cb))))
    return float(np.mean(per_channel))


def rotate_valid(image, degrees):
    """Bilinear rotation about the centre (counter-clockwise as displayed), cropped to the largest
    centred axis-aligned square whose every pixel interpolates between four real sample pixels."""
    h, w = image.shape[:2]
    t = np.deg2rad(degrees)
    c, s = np.cos(t), np.sin(t)
    # A square of half-side r maps into the source within r (|c| + |s|) along each axis.
    reach = abs(c) + abs(s)
    n = int(np.floor((min(h, w) - 1) / reach + 1e-9)) + 1
    r = (n - 1) / 2
    u = np.arange(n) - r
    y, x = np.meshgrid(u, u, indexing="ij")  # y down (rows), x right (columns)
    # Inverse map of a counter-clockwise display rotation (y axis points down).
    sx = c * x - s * y + (w - 1) / 2
    sy = s * x + c * y + (h - 1) / 2
    x0 = np.clip(np.floor(sx).astype(np.int64), 0, w - 2)
    y0 = np.clip(np.floor(sy).astype(np.int64), 0, h - 2)
    fx = np.clip(sx - x0, 0, 1)[:, :, None]
    fy = np.clip(sy - y0, 0, 1)[:, :, None]
    top = image[y0, x0] * (1 - fx) + image[y0, x0 + 1] * fx
    bottom = image[y0 + 1, x0] * (1 - fx) + image[y0 + 1, x0 + 1] * fx
    return top * (1 - fy) + bottom * fy


def rotation_bank(sample):
    """The sample (H x W x C, as given) and its bilinear rotations by 90, 120, 210, 240 and 330
    degrees, each cropped to its fully valid interior: a list of six float64 arrays in the input's
    value units. 90 degrees is an exact np.rot90 (bilinear at grid-aligned angles is a permutation)."""
    img = np.asarray(sample, dtype=np.float64)
    if img.ndim == 2:
        img = img[:, :, None]
    bank = []
    for angle in BANK_ANGLES:
        if angle == 0:
            bank.append(img)
        elif angle % 90 == 0:
            bank.append(np.rot90(img, angle // 90))
        else:
            bank.append(rotate_valid(img, angle))
    return bank


def _patches(image):
    """All PATCH x PATCH windows of an H x W x C image as (N, PATCH * PATCH * C) rows."""
    win = np.lib.stride_tricks.sliding_window_view(image, (PATCH, PATCH), axis=(0, 1))
    return win.reshape(-1, win.shape[2] * PATCH * PATCH)


def _nearest_in_chunk(bank, queries_t, start, stop):
    """Index (into bank) and float32 squared distance of each query's nearest row of bank[start:stop]."""
    d2 = bank[start:stop] @ queries_t  # (rows, queries): the fast operand order for a plain BLAS
    best = d2.argmin(axis=0)
    return best + start, d2[best, np.arange(d2.shape[1])]


def _nearest_patches(output, sample, patches=2000, seed=0, threads=None, chunk=8192, bank=None):
    """Random 7 x 7 windows of the output matched, brute force, to every 7 x 7 window of
    rotation_bank(sample) (or of `bank`, images in 0..255): (RMS distance of each, in 0..255 units;
    where each match lies in the sample, (x, y) of its centre in the sample's pixels, the rotation
    undone, None with a bank given; (x, y) of each window's centre in the output)."""
    out = as_rgb255(output, "output")
    if min(out.shape[:2]) < PATCH:
        raise ValueError(f"output must be at least {PATCH} x {PATCH} pixels, got {out.shape[:2]}")
    given = bank is not None
    unturned = None if given else as_rgb255(sample, "sample")
    bank = bank if given else rotation_bank(unturned)
    if min(min(img.shape[:2]) for img in bank) < PATCH:
        raise ValueError(f"sample is too small for {PATCH} x {PATCH} patches of its rotations")
    rows, cols = out.shape[0] - PATCH + 1, out.shape[1] - PATCH + 1
    rng = np.random.default_rng(seed)
    picks = rng.choice(rows * cols, size=patches, replace=patches > rows * cols)
    windows = np.lib.stride_tricks.sliding_window_view(out, (PATCH, PATCH), axis=(0, 1))
    q = windows[picks // cols, picks % cols].reshape(len(picks), -1)
    b = np.concatenate([_patches(img) for img in bank])
    # Centred, |b|^2 - 2 b.q is small enough for float32 to rank candidates; the winner's distance
    # is then recomputed exactly in float64, so exact copies give 0 and the threshold is sharp.
    centre = b.mean(axis=0)
    qc, bc = q - centre, b - centre
    # One matmul gives |b|^2 - 2 b.q (|q|^2 does not change the ranking): b gets a column |b|^2,
    # q a column 1. Float32 halves the time, which the plain reference BLAS makes matter.
    bank_rows = np.concatenate([bc, np.einsum("ij,ij->i", bc, bc)[:, None]], axis=1).astype(np.float32)
    queries_t = np.ascontiguousarray(np.concatenate([-2.0 * qc, np.ones((len(qc), 1))], axis=1).T, np.float32)
    spans = [(s, min(s + chunk, len(b))) for s in range(0, len(b), chunk)]
    workers = max(1, min(len(spans), threads or os.cpu_count() or 1))
    with ThreadPoolExecutor(workers) as pool:  # BLAS releases the GIL: chunks run in parallel
        found = list(pool.map(lambda span: _nearest_in_chunk(bank_rows, queries_t, *span), spans))
    index, value = found[0]
    for i, v in found[1:]:  # in chunk order, strict <: ties go to the lowest index whatever the threads
        better = v < value
        index, value = np.where(better, i, index), np.where(better, v, value)
    rms = np.sqrt(np.mean((q - b[index]) ** 2, axis=1))
    at = np.stack([picks % cols, picks // cols], axis=1) + PATCH // 2
    return rms, None if given else _bank_positions(bank, unturned.shape, index), at


def _bank_positions(bank, sample_shape, index):
    """(x, y) in the sample of the centres of bank windows `index` (rows of the concatenated banks)."""
    h, w = sample_shape[:2]
    starts = np.cumsum([0] + [(img.shape[0] - PATCH + 1) * (img.shape[1] - PATCH + 1) for img in bank])
    xy = np.zeros((len(index), 2))
    for r, (img, angle) in enumerate(zip(bank, BANK_ANGLES)):
        mine = (index >= starts[r]) & (index < starts[r + 1])
        local = index[mine] - starts[r]
        cols = img.shape[1] - PATCH + 1
        y = local // cols + PATCH // 2 - (img.shape[0] - 1) / 2  # centre offsets in the turned image
        x = local % cols + PATCH // 2 - (img.shape[1] - 1) / 2
        t = np.deg2rad(angle)
        c, s = np.cos(t), np.sin(t)
        # rotate_valid's inverse map (np.rot90 by 90 degrees is the same map, exactly).
        xy[mine, 0] = c * x - s * y + (w - 1) / 2
        xy[mine, 1] = s * x + c * y + (h - 1) / 2
    return xy


def nn7r(output, sample, patches=2000, seed=0, threads=None, chunk=8192):
    """Nearest-patch distance to the sample's rotation bank.

    output, sample: H x W (x C) images (uint8 or float in [0, 1]). `patches` random 7 x 7 windows of
    the output (rng seeded with `seed`, drawn without replacement when there are enough) are each
    matched, brute force, to every 7 x 7 window of rotation_bank(sample). Returns (mean RMS distance
    per value, copy fraction = share of windows whose distance is below 2), both in 0..255 units.
    threads: None = all cores (the result does not depend on it)."""
    rms = _nearest_patches(output, sample, patches, seed, threads, chunk)[0]
    return float(rms.mean()), float(np.mean(rms < COPY_THRESHOLD))


REPETITION_CELLS = 8  # the sample is cut into 8 x 8 cells for the repetition entropy


def entropy_of_positions(xy, sample_shape, cells=REPETITION_CELLS):
    """Shannon entropy of the cells (cells x cells over the sample) that the positions fall in, over
    its largest value log(cells^2): 1 = the sample drawn on evenly, 0 = one cell copied everywhere."""
    h, w = sample_shape[:2]
    cx = np.clip((xy[:, 0] + 0.5) * cells // w, 0, cells - 1).astype(np.int64)
    cy = np.clip((xy[:, 1] + 0.5) * cells // h, 0, cells - 1).astype(np.int64)
    counts = np.bincount(cy * cells + cx, minlength=cells * cells)
    p = counts[counts > 0] / counts.sum()
    return float(-np.sum(p * np.log(p)) / np.log(cells * cells))


def repetition_entropy(output, sample, patches=2000, seed=0, threads=None):
    """How evenly an output draws on its sample: the nearest sample windows of nn7r's patches, placed
    in the sample (rotations undone), binned on 8 x 8 cells, and the normalised entropy of the bins."""
    xy = _nearest_patches(output, sample, patches, seed, threads)[1]
    return entropy_of_positions(xy, np.asarray(sample).shape)


def box_downsample(image, factor):
    """The mean of each factor x factor block of an H x W x C float image (a trailing part short of a
    block is dropped)."""
    a = np.asarray(image, np.float64)
    if factor == 1:
        return a
    h, w = a.shape[0] // factor * factor, a.shape[1] // factor * factor
    if h == 0 or w == 0:
        raise ValueError(f"image of {a.shape[1]} x {a.shape[0]} pixels is smaller than one {factor} x {factor} block")
    return a[:h, :w].reshape(h // factor, factor, w // factor, factor, -1).mean(axis=(1, 3))


SCALES = (1, 2, 4)  # NN7r at 1/1, 1/2 and 1/4: box-downsampled output and sample alike


def nn7r_by_scale(output, sample, scales=SCALES, patches=2000, seed=0, threads=None):
    """NN7r with the output and every image of the sample's rotation bank box-downsampled alike by
    each factor: the coarse structure that 7 x 7 windows at 1/1 cannot see. (The bank is turned at
    full resolution, as the copies in an output are, then downsampled.)"""
    out = as_rgb255(output, "output")
    bank = rotation_bank(as_rgb255(sample, "sample"))
    return [float(_nearest_patches(box_downsample(out, f) / 255.0, None, patches, seed, threads,
                                   bank=[box_downsample(img, f) for img in bank])[0].mean()) for f in scales]


_KERNEL = np.array([1, 4, 6, 4, 1], np.float64) / 16  # Burt-Adelson's binomial 5-tap


def _blur(image, axis):
    pad = [(0, 0)] * image.ndim
    pad[axis] = (2, 2)
    p = np.pad(image, pad, mode="reflect")
    n = image.shape[axis]
    return sum(k * np.take(p, np.arange(i, i + n), axis=axis) for i, k in enumerate(_KERNEL))


def _reduce(image):
    return _blur(_blur(image, 0), 1)[::2, ::2]


def _expand(image, shape):
    up = np.zeros((2 * image.shape[0], 2 * image.shape[1]))
    up[::2, ::2] = image
    return (4 * _blur(_blur(up, 0), 1))[:shape[0], :shape[1]]  # 4: the zeros inserted


def laplacian_bands(image, bands=3):
    """The `bands` finest bands of a Burt-Adelson Laplacian pyramid of an H x W grey image (reflected
    borders), finest first: band k = G_k - expand(G_{k+1})."""
    g = np.asarray(image, np.float64)
    out = []
    for _ in range(bands):
        if min(g.shape) < 2:
            raise ValueError(f"image too small for {bands} pyramid bands")
        coarser = _reduce(g)
        out.append(g - _expand(coarser, g.shape))
        g = coarser
    return out


def pixel_band_energies(output, sample, bands=3):
    """Energy (mean square, 0..255 units) of each of the `bands` finest Laplacian-pyramid bands of
    the output over the sample's, computed on the mean over R, G, B; finest first. 1.0 at a band
    means the output has the sample's contrast at that scale. Returns a list of floats."""
    def energies(image, name):
        grey = as_rgb255(image, name).mean(axis=2)
        return [float(np.mean(band ** 2)) for band in laplacian_bands(grey, bands)]
    mine = energies(output, "output")
    theirs = energies(sample, "sample")
    return [a / max(b, 1e-12) for a, b in zip(mine, theirs)]


def central_crop(image, size=PROTOCOL_CROP):
    a = np.asarray(image)
    h, w = a.shape[:2]
    if h < size or w < size:
        raise ValueError(f"image of {w} x {h} pixels is smaller than the {size} x {size} scoring window")
    y, x = (h - size) // 2, (w - size) // 2
    return a[y:y + size, x:x + size]


def scores(output, sample, patches=2000, seed=0, threads=None):
    """The note's metrics of the whole `output` against the whole `sample`: {"w1", "nn7r",
    "copy_fraction", "band_ratios", "nn7r_by_scale", "repetition_entropy"} in 0..255 units
    (band_ratios: three ratios, finest first; nn7r_by_scale: at 1/1, 1/2, 1/4)."""
    rms, xy, _ = _nearest_patches(output, sample, patches, seed, threads)
    coarse = nn7r_by_scale(output, sample, SCALES[1:], patches=patches, seed=seed, threads=threads)
    return {
        "w1": w1_histogram(output, sample),
        "nn7r": float(rms.mean()),
        "copy_fraction": float(np.mean(rms < COPY_THRESHOLD)),
        "band_ratios": pixel_band_energies(output, sample),
        "nn7r_by_scale": [float(rms.mean())] + coarse,
        "repetition_entropy": entropy_of_positions(xy, np.asarray(sample).shape),
    }


def flat_protocol_scores(output, sample, patches=2000, seed=0, threads=None):
    """The note's flat protocol: scores() of the central 224 x 224 of `output` (256 x 256 in the
    protocol) against the whole `sample` (128 x 128)."""
    return scores(central_crop(output), sample, patches=patches, seed=seed, threads=threads)
