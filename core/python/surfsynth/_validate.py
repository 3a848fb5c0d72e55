"""Validation at the edge: every public function checks its arguments here, once, and raises a
ValueError (or TypeError for a wrong kind of object) that names the argument and what was wrong."""
from __future__ import annotations

import numbers
import os

import numpy as np

from .limits import MAX_LEVELS


def check_int(name, value, lo=None, hi=None):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    if lo is not None and value < lo or hi is not None and value > hi:
        span = f"between {lo} and {hi}" if hi is not None else f"at least {lo}"
        raise ValueError(f"{name} must be {span}, got {value}")
    return value


def check_choice(name, value, choices):
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
    return value


def check_levels(levels):
    return check_int("levels", levels, 1, MAX_LEVELS)


def load_image_file(path):
    from .image_io import read_image

    return read_image(path).pixels


def as_image(image, name="image"):
    """Returns an H x W x C float32 array (C in 1..4) with values in the sample's own encoding:
    8-bit images are divided by 255, 16-bit by 65535, float images are kept as they are."""
    if isinstance(image, (str, os.PathLike)):
        image = load_image_file(os.fspath(image))
    if not isinstance(image, np.ndarray):
        try:
            image = np.asarray(image)
        except Exception as exc:
            raise TypeError(f"{name} must be a numpy array or an image file path, got {type(image).__name__}") from exc
    if image.dtype == object or image.dtype.kind not in "uif":
        raise TypeError(f"{name} must hold numbers (uint8, uint16 or float), got dtype {image.dtype}")
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3:
        raise ValueError(f"{name} must be an H x W or H x W x C array, got shape {image.shape}")
    h, w, c = image.shape
    if h == 0 or w == 0:
        raise ValueError(f"{name} is empty (shape {image.shape})")
    if not 1 <= c <= 4:
        raise ValueError(f"{name} must have 1 to 4 channels (grey, grey+alpha, RGB, RGBA), got {c}")
    if image.dtype == np.uint8:
        out = image.astype(np.float32) / 255.0
    elif image.dtype == np.uint16:
        out = image.astype(np.float32) / 65535.0
    elif image.dtype.kind in "ui":
        raise TypeError(f"{name} with integer dtype {image.dtype} is ambiguous: use uint8, uint16 or float")
    else:
        out = image.astype(np.float32)
        if not np.all(np.isfinite(out)):
            bad = np.argwhere(~np.isfinite(out))[0]
            raise ValueError(f"{name} has a non-finite value (NaN or infinity) at row {bad[0]}, column {bad[1]}")
    return np.ascontiguousarray(out)


def as_face_values(values, count, name):
    a = np.asarray(values, dtype=np.float32)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must be an (F, 3) array, got shape {a.shape}")
    if a.shape[0] != count:
        raise ValueError(f"{name} has {a.shape[0]} rows, the finest level has {count} faces")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has non-finite values")
    return np.ascontiguousarray(a)


def mesh_arrays(vertices, faces):
    """The one conversion of a caller's mesh: (V, 3) float64 and (F, 3) int64, C-contiguous. Shapes and
    dtypes are checked here; what the indices and coordinates mean is checked once, in the core."""
    try:
        v = np.asarray(vertices)
        f = np.asarray(faces)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"vertices and faces must be array-like: {exc}") from exc
    if v.dtype == object or v.dtype.kind not in "uif":
        raise ValueError(f"vertices must be a numeric (V, 3) array, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must be a (V, 3) array, got shape {v.shape}")
    if f.dtype == object or f.dtype.kind not in "iu":
        if f.size == 0 and f.dtype.kind == "f":
            f = f.astype(np.int64)
        else:
            raise ValueError(f"faces must be an integer (F, 3) array, got dtype {f.dtype}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must be an (F, 3) array of triangles, got shape {f.shape}")
    if f.dtype.kind == "u" and f.size and int(f.max()) > np.iinfo(np.int64).max:  # int(): no float rounding
        raise ValueError("faces has indices beyond the int64 range")
    return np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int64)


def options_copy(options_type, options):
    """A fresh `options_type` (a bound options struct) holding every field of its table (FIELDS) from
    `options`, or the defaults when it is None; the caller's object is never changed."""
    if options is not None and not isinstance(options, options_type):
        raise TypeError(f"options must be a surfsynth.{options_type.__name__}, got {type(options).__name__}")
    out = options_type()
    if options is not None:
        for field in options_type.FIELDS:
            setattr(out, field[0], getattr(options, field[0]))
    return out
