"""Baking a synthesized surface into an image on another mesh's UV map (done natively, no Blender)."""
from __future__ import annotations

import warnings

import numpy as np

from . import _core
from ._validate import check_choice, check_int
from .limits import (DEFAULT_BAKE_MARGIN, DEFAULT_BAKE_SIZE, DEFAULT_SEAM_BAND, MAX_BAKE_MARGIN, MAX_BAKE_SIZE,
                     MAX_THREADS)
from .progress import native_progress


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
    if np.dtype(dtype).kind == "i" and a.dtype.kind not in "ui":
        raise TypeError(f"{name} must hold integers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=dtype)


def _check_bake_arguments(size, margin, threads, progress):
    size = check_int("size", size, 1, MAX_BAKE_SIZE)
    margin = check_int("margin", margin, 0, MAX_BAKE_MARGIN)
    threads = 0 if threads is None else check_int("threads", threads, 1, MAX_THREADS)
    if progress is not None and not callable(progress):
        raise TypeError("progress must be None or a callable progress(stage, done, total) -> bool")
    return size, margin, threads


def bake(source_vertices, source_faces, source_colors, target_vertices, target_faces, target_uvs, size=DEFAULT_BAKE_SIZE,
         margin=DEFAULT_BAKE_MARGIN, threads=None, progress=None):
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
        size, margin, threads, native_progress(progress))
    return BakeResult(image, filled, stats)


BAKE_MODES = ("sample", "faces")
BAKE_FILTERS = ("auto", "nearest", "bilinear", "bicubic")
BAKE_MAPS = ("affine", "similarity")


def bake_texture(result, target_vertices=None, target_faces=None, target_uvs=None, size=DEFAULT_BAKE_SIZE, margin=DEFAULT_BAKE_MARGIN, mode="sample",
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
    target_uvs: (F_target, 3, 2) per-corner UVs in [0, 1]. No target: the result's uv_target (the one
    synthesize turned the copies to, whose bake copies whole sample pixels). A target the copies were
    not turned to is baked too, resampled and softer: stats["notes"] and a UserWarning say so.
    Returns a BakeResult whose image is (size, size, C) float32 in the sample's encoding, row 0 at v = 1."""
    from .synthesis import SynthesisResult

    if not isinstance(result, SynthesisResult):
        raise TypeError(f"result must be a surfsynth.SynthesisResult, got {type(result).__name__}")
    check_choice("mode", mode, BAKE_MODES)
    (target_vertices, target_faces, target_uvs), note = _bake_target(result, target_vertices, target_faces,
                                                                     target_uvs, mode == "sample")
    if mode == "faces":
        return bake(result.vertices, result.faces, result.face_colors, target_vertices, target_faces, target_uvs,
                    size=size, margin=margin, threads=threads, progress=progress)
    if result.sample_image is None:
        raise ValueError("this result does not carry its sample image; use mode='faces'")
    sample = np.asarray(result.sample_image, dtype=np.float32)
    if sample.ndim == 2:
        sample = sample[:, :, None]
    image, filled, stats = _bake_through_coordinates(result, sample, target_vertices, target_faces, target_uvs,
                                                     size, margin, seam_band, filter, map, threads, progress)
    stats["mode"] = mode
    if note:
        stats.setdefault("notes", []).append(note)
        warnings.warn(note, UserWarning, stacklevel=2)
    return BakeResult(image, filled, stats)


def _same_arrays(given, kept):
    return all(np.shape(a) == np.shape(b) and np.array_equal(np.asarray(a, dtype=b.dtype), b)
               for a, b in zip(given, kept))


def _bake_target(result, vertices, faces, uvs, reads_copies):
    """The bake target (the result's uv_target when none is given) and a note when the bake reads
    copies that were not turned to this target's texel grid (the caller warns once the bake is done)."""
    given = [x is not None for x in (vertices, faces, uvs)]
    if not any(given):
        if result.uv_target is None:
            raise ValueError("no bake target: give target_vertices, target_faces and target_uvs, or synthesize "
                             "with uv_target=(vertices, faces, uvs) and bake to it by giving none")
        return result.uv_target, None
    if not all(given):
        raise ValueError("give all of target_vertices, target_faces and target_uvs, or none of them (the "
                         "result's uv_target)")
    target = (vertices, faces, uvs)
    note = None
    turnable = result.stats.get("search") == "coherent" and result.stats.get("coherent_options", {}).get(
        "continuation") != "lattice"
    if reads_copies and turnable:
        if result.uv_target is None:
            note = ("the copies were not turned to this target's UV map (synthesize had no uv_target): the bake "
                    "resamples them, softer; pass uv_target=(target_vertices, target_faces, target_uvs) to "
                    "synthesize for copies of whole sample pixels")
        elif not _same_arrays(target, result.uv_target):
            note = ("the copies were turned to another UV map (synthesize's uv_target) than this target's: the "
                    "bake resamples them, softer; bake to the uv_target, or synthesize with this one")
    return target, note


def _bake_through_coordinates(result, sample, target_vertices, target_faces, target_uvs, size, margin, seam_band,
                              filter, map, threads, progress, normal_channel=-1, target_tangents=None,
                              target_normals=None):
    """The native bake of `sample` (H x W x C) read through result.source_coords, arguments checked:
    (image, filled, stats). Shared by bake_texture and bake_material."""
    size, margin, threads = _check_bake_arguments(size, margin, threads, progress)
    if isinstance(seam_band, bool) or not isinstance(seam_band, (int, float)) or not 0 <= seam_band <= 0.5:
        raise ValueError(f"seam_band must be a number between 0 and 0.5, got {seam_band!r}")
    check_choice("filter", filter, BAKE_FILTERS)
    check_choice("map", map, BAKE_MAPS)
    return _core.bake_sample(
        _array(result.vertices, "source_vertices", np.float64, (3,)),
        _array(result.faces, "source_faces", np.int32, (3,)),
        np.ascontiguousarray(result.source_coords, dtype=np.float32),
        np.ascontiguousarray(sample, dtype=np.float32),
        _array(target_vertices, "target_vertices", np.float64, (3,)),
        _array(target_faces, "target_faces", np.int32, (3,)),
        _array(target_uvs, "target_uvs", np.float32, (3, 2)),
        size, margin, float(seam_band), filter, map, threads, native_progress(progress),
        normal_channel=normal_channel, target_tangents=_corner_array(target_tangents, "target_tangents", 4),
        target_normals=_corner_array(target_normals, "target_normals", 3))


def _corner_array(value, name, width):
    if value is None:
        return None
    a = np.asarray(value)
    if a.dtype == object or a.dtype.kind not in "uif":
        raise TypeError(f"{name} must be a numeric (F, 3, {width}) array")
    if a.ndim != 3 or a.shape[1:] != (3, width):
        raise ValueError(f"{name} must be an (F, 3, {width}) array of per-corner values, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float32)


def bake_material(result, target_vertices=None, target_faces=None, target_uvs=None, target_tangents=None,
                  size=DEFAULT_BAKE_SIZE, margin=DEFAULT_BAKE_MARGIN,
                  target_normals=None, seam_band=DEFAULT_SEAM_BAND, filter="auto", map="affine", threads=None,
                  progress=None):
    """Bakes every map of the material a SynthesisResult was made from onto the target's UV layout,
    all through the same source coordinates (one closest-point pass, every map read together).

    Returns {map name: (size, size, C) float32}, C = 3 for base_color and normal, 1 for the scalar
    maps; values as they will be stored in a PNG, in [0, 1], row 0 at v = 1. The normal map is
    encoded as colour the way Blender's Normal Map node reads it (tangent space, OpenGL, Y up): each
    texel's sample normal is turned from the sample's frame through its face's copy orientation into
    the target's tangent frame there, keeping the length it was read with (as the sample's own
    encoding: filtered maps hold vectors shorter than one; the renderer normalises). target_tangents: (F, 3, 4) per-corner tangent xyz and bitangent
    sign (MikkTSpace, as Blender computes for the UV map); None: each face's direction of increasing
    u from the UV derivatives, sign from the UV winding. target_normals: (F, 3, 3) per-corner shading
    normals; None: area-weighted vertex normals (smooth shading). Other arguments as bake_texture."""
    from .synthesis import SynthesisResult

    if not isinstance(result, SynthesisResult):
        raise TypeError(f"result must be a surfsynth.SynthesisResult, got {type(result).__name__}")
    if result.material is None:
        raise ValueError("this result was synthesized from an image, not a material: use bake_texture, or "
                         "synthesize with image=surfsynth.load_material(...)")
    (target_vertices, target_faces, target_uvs), note = _bake_target(result, target_vertices, target_faces,
                                                                     target_uvs, True)
    maps = result.material.maps
    # One sample with every map's channels side by side; the normal map decoded to [-1, 1] last.
    names = [name for name in maps if name != "normal"]
    layers = [maps[name] for name in names]
    spans, at = {}, 0
    for name, layer in zip(names, layers):
        spans[name] = (at, at + layer.shape[2])
        at += layer.shape[2]
    normal_channel = -1
    if "normal" in maps:
        normal_channel = at
        layers.append(maps["normal"] * 2.0 - 1.0)
        spans["normal"] = (at, at + 3)
        at += 3
    if at > 64:
        raise ValueError(f"the material has {at} channels in all; at most 64 bake together")
    image, _, _ = _bake_through_coordinates(result, np.concatenate(layers, axis=2), target_vertices, target_faces,
                                            target_uvs, size, margin, seam_band, filter, map, threads, progress,
                                            normal_channel, target_tangents, target_normals)
    baked = {}
    for name in maps:
        lo, hi = spans[name]
        values = image[:, :, lo:hi]
        if name == "normal":  # texels beyond the islands and the margin: the unperturbed normal
            empty = ~np.any(values != 0, axis=2)
            values = np.where(empty[:, :, None], np.array([0, 0, 1], dtype=np.float32), values) * 0.5 + 0.5
        baked[name] = np.ascontiguousarray(np.clip(values, 0.0, 1.0), dtype=np.float32)
    if note:
        warnings.warn(note, UserWarning, stacklevel=2)
    return baked
