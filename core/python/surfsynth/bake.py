"""Baking a synthesized surface into an image on another mesh's UV map (done natively, no Blender)."""
from __future__ import annotations

import numpy as np

from . import _core
from ._validate import check_choice, check_int


class BakeResult:
    """image: (size, size, 3) float32, row 0 at the top (v = 1), in the colours' encoding;
    filled: (size, size) bool, texels whose centre lies inside a UV triangle; stats: counts, seconds."""

    def __init__(self, image, filled, stats):
        self.image = image
        self.filled = filled
        self.stats = stats


def _array(value, name, dtype, shape_tail):
    a = np.asarray(value)
    if a.dtype == object:
        raise TypeError(f"{name} must be a numeric array")
    if a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail:
        want = "(N, " + ", ".join(map(str, shape_tail)) + ")"
        raise ValueError(f"{name} must be a {want} array, got shape {a.shape}")
    if dtype is np.int32 and a.dtype.kind not in "ui":
        raise TypeError(f"{name} must hold integers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=dtype)


def _check_bake_arguments(size, margin, threads, progress):
    size = check_int("size", size, 1, 16384)
    margin = check_int("margin", margin, 0, 1024)
    threads = 0 if threads is None else check_int("threads", threads, 1, 1024)
    if progress is not None and not callable(progress):
        raise TypeError("progress must be None or a callable progress(stage, done, total) -> bool")
    return size, margin, threads


def bake(source_vertices, source_faces, source_colors, target_vertices, target_faces, target_uvs, size=1024,
         margin=8, threads=None, progress=None):
    """Bakes the per-face colours of the source surface onto the target mesh's UV layout.

    Each texel inside a UV triangle of the target takes the colour of the source face closest to
    the 3-D point at that texel; `margin` rings of texels around the islands are filled by dilation.
    target_uvs: (F_target, 3, 2) per-corner UVs in [0, 1]. Returns a BakeResult."""
    size, margin, threads = _check_bake_arguments(size, margin, threads, progress)
    image, filled, stats = _core.bake(
        _array(source_vertices, "source_vertices", np.float64, (3,)),
        _array(source_faces, "source_faces", np.int32, (3,)),
        _array(source_colors, "source_colors", np.float32, (3,)),
        _array(target_vertices, "target_vertices", np.float64, (3,)),
        _array(target_faces, "target_faces", np.int32, (3,)),
        _array(target_uvs, "target_uvs", np.float32, (3, 2)),
        size, margin, threads, progress)
    return BakeResult(image, filled, stats)


BAKE_MODES = ("sample", "faces")
BAKE_FILTERS = ("auto", "nearest", "bilinear", "bicubic")
BAKE_MAPS = ("affine", "similarity")
DEFAULT_SEAM_BAND = 0.5


def bake_texture(result, target_vertices, target_faces, target_uvs, size=1024, margin=8, mode="sample",
                 seam_band=DEFAULT_SEAM_BAND, filter="auto", map="affine", threads=None,
                 progress=None):
    """Bakes a SynthesisResult onto the target mesh's UV layout.

    mode "sample" (default): each texel goes to the closest point of the synthesized surface, then
    through that face's corner coordinates (result.source_coords) into the input sample as the user
    gave it, read bilinearly at full resolution: the image has the sample's channels and is as crisp
    as the sample wherever copied patches hold together. Where two faces meeting at an edge copy
    from different places (a cut), texels within `seam_band` of the face height (0..0.5) blend the
    two copies, so a cut is not a hard line. mode "faces": each texel takes its closest face's flat
    colour (the per-face result, three channels). filter (mode "sample"): "auto" reads whole sample
    pixels where a texel is about one sample pixel and the copy runs along the pixel grid, bilinear
    for the other copies at that size, bicubic where the bake magnifies the sample; or one of
    "nearest", "bilinear", "bicubic" everywhere. map: "affine" reads each face through its three corner
    coordinates (continuous inside a copied patch, blended only at cuts), "similarity" through the
    best-fitting rotation and uniform scale (undistorted, blended at every edge).
    target_uvs: (F_target, 3, 2) per-corner UVs in [0, 1]. Returns a BakeResult whose image is
    (size, size, C) float32 in the sample's encoding, row 0 at v = 1."""
    from .synthesis import SynthesisResult

    if not isinstance(result, SynthesisResult):
        raise TypeError(f"result must be a surfsynth.SynthesisResult, got {type(result).__name__}")
    check_choice("mode", mode, BAKE_MODES)
    if mode == "faces":
        return bake(result.vertices, result.faces, result.face_colors, target_vertices, target_faces, target_uvs,
                    size=size, margin=margin, threads=threads, progress=progress)
    size, margin, threads = _check_bake_arguments(size, margin, threads, progress)
    if isinstance(seam_band, bool) or not isinstance(seam_band, (int, float)) or not 0 <= seam_band <= 0.5:
        raise ValueError(f"seam_band must be a number between 0 and 0.5, got {seam_band!r}")
    check_choice("filter", filter, BAKE_FILTERS)
    check_choice("map", map, BAKE_MAPS)
    if result.sample_image is None:
        raise ValueError("this result does not carry its sample image; use mode='faces'")
    sample = np.asarray(result.sample_image, dtype=np.float32)
    if sample.ndim == 2:
        sample = sample[:, :, None]
    image, filled, stats = _core.bake_sample(
        _array(result.vertices, "source_vertices", np.float64, (3,)),
        _array(result.faces, "source_faces", np.int32, (3,)),
        np.ascontiguousarray(result.source_coords, dtype=np.float32),
        np.ascontiguousarray(sample),
        _array(target_vertices, "target_vertices", np.float64, (3,)),
        _array(target_faces, "target_faces", np.int32, (3,)),
        _array(target_uvs, "target_uvs", np.float32, (3, 2)),
        size, margin, float(seam_band), filter, map, threads, progress)
    stats["mode"] = mode
    return BakeResult(image, filled, stats)
