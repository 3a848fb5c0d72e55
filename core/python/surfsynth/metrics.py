"""How faithful a synthesized texture is to its sample (docs/design.md, "Decisions").

- w1: per-channel Wasserstein-1 distance between the area-weighted histogram of the result (at most
  W1_FACES of its finest faces, drawn at random) and the sample's finest analysis level (as many of
  its faces), the paper's first-order claim, averaged over channels.
- neighbourhood_energy: mean best-match squared distance (per value compared) of result
  neighbourhoods to the sample's, over the sample's variance: low = locally like the sample.
- band_energy_ratio: per level k >= 1, the area-weighted mean squared Laplacian of the result (over
  at most BAND_FACES faces per level) over the sample's: 1 = the same contrast in that frequency
  band. Both pyramids are measured with kernels of the same width relative to their faces (sigma
  the mean adjacent-centroid distance): with the paper's largest distance, a surface's kernels are
  1.6-1.9 times wider than the lattice's, and the sample itself laid on the flat square scored
  0.50 / 0.87 / 2.08 (granite) instead of 1.
- coverage: the fraction of the sample's finest candidate faces that the result uses.
"""
from __future__ import annotations

import numpy as np

from . import _core


def wasserstein1(a, wa, b, wb):
    """W1 between two weighted 1-D samples: the integral of |CDF_a - CDF_b|."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    wa = np.asarray(wa, np.float64) / np.sum(wa)
    wb = np.asarray(wb, np.float64) / np.sum(wb)
    values = np.concatenate([a, b])
    weights = np.concatenate([wa, -wb])
    order = np.argsort(values, kind="stable")
    values, weights = values[order], weights[order]
    cdf_gap = np.cumsum(weights)[:-1]
    return float(np.sum(np.abs(cdf_gap) * np.diff(values)))


def _sample_finest(analysis):
    return np.concatenate([g.gaussian[-1] for g in analysis.grids])


# W1 from at most this many finest faces of the result and of the sample, each drawn at random (seeded):
# the estimate's own spread is about 1/sqrt(n) of the histogram's width, far below the differences
# measured, at a fraction of the sort.
W1_FACES = 200_000
# Band energies from at most this many faces per surface level (seeded): within 1.3% of every face's
# figure on the genus-4 rock058 case (2.1M finest faces), at 0.4 of the whole pyramid's time.
BAND_FACES = 100_000


def first_order_distance(result, analysis, faces=W1_FACES, seed=0):
    sample = _sample_finest(analysis)
    areas = result.hierarchy.areas(-1)
    values = result.face_appearance
    rng = np.random.default_rng(seed)
    if faces is not None and len(areas) > faces:
        chosen = rng.choice(len(areas), size=faces, replace=False)
        areas, values = areas[chosen], values[chosen]
    if faces is not None and len(sample) > faces:
        sample = sample[rng.choice(len(sample), size=faces, replace=False)]
    ones = np.ones(len(sample))
    return [wasserstein1(values[:, c], areas, sample[:, c], ones) for c in range(3)]


def _neighbourhood_energy_and_candidates(result, analysis, queries=2000, seed=0):
    h = result.hierarchy
    k = h.levels - 1
    n = h.face_counts[k]
    faces = np.sort(np.random.default_rng(seed).choice(n, size=min(queries, n), replace=False)).astype(np.int32)
    d2, entries, candidates = _core.best_match_distances(h.native, k, result.face_appearance, analysis.native, faces)
    per_value = d2 / np.maximum(entries, 1)
    variance = float(np.mean(np.var(_sample_finest(analysis), axis=0)))
    return float(np.mean(per_value) / max(variance, 1e-12)), int(candidates)


def neighbourhood_energy(result, analysis, queries=2000, seed=0):
    return _neighbourhood_energy_and_candidates(result, analysis, queries, seed)[0]


def band_energy(pyramid, areas_per_level):
    out = []
    for k in range(1, len(pyramid.laplacian)):
        lap = pyramid.laplacian[k]
        w = areas_per_level[k]
        out.append(float(np.sum(w[:, None] * lap.astype(np.float64) ** 2) / (3 * np.sum(w))))
    return out


def surface_band_energies(hierarchy, finest_values, upsample, faces=BAND_FACES):
    """band_energy() of values on a surface hierarchy, through kernels as wide as the lattice's, over at
    most `faces` faces per level (None: every face)."""
    return hierarchy.band_energies(finest_values, upsample=upsample, kernel_width="mean",
                                   faces=faces if faces is not None else max(hierarchy.face_counts))


def band_energy_ratio(result, analysis):
    mine = surface_band_energies(result.hierarchy, result.face_appearance, result.upsample)
    # The analysis pyramid's own bands: on the lattice every adjacent-centroid distance is the same,
    # so its (paper) kernels are the mean-width ones (tests/cpp/test_pyramid.cpp).
    lattice = analysis.hierarchy
    areas = [lattice.areas(k) for k in range(lattice.levels)]
    theirs = np.mean([band_energy(g, areas) for g in analysis.grids], axis=0)
    return [float(a / max(b, 1e-20)) for a, b in zip(mine, theirs)]


def coverage(result, analysis, candidates=None):
    """`candidates`: the finest level's candidate count when known (best_match_distances gives it)."""
    lattice = analysis.hierarchy
    eligible = candidates if candidates is not None else 2 * int(lattice.eligible(lattice.levels - 1).sum())
    used = np.zeros(2 * lattice.face_counts[-1], bool)  # source ids: grid * F + face
    used[result.source[result.source >= 0]] = True
    return float(np.count_nonzero(used) / max(eligible, 1))


def evaluate(result, image=None, queries=2000):
    """All measures of a SynthesisResult against its sample (the result's own analysis pyramid;
    `image` is accepted for symmetry with the API and must be the sample the result was made from)."""
    del image  # the result carries the analysis pyramid it was made from
    analysis = result.analysis
    w1 = first_order_distance(result, analysis)
    energy, candidates = _neighbourhood_energy_and_candidates(result, analysis, queries)
    bands = band_energy_ratio(result, analysis)
    used = coverage(result, analysis, candidates)
    return {
        "w1": float(np.mean(w1)),
        "w1_per_channel": w1,
        "neighbourhood_energy": energy,
        "band_energy_ratio": bands,
        "coverage": used,
    }
