"""A material as a sample: the aligned maps of one surface (base colour, roughness, normal, height...).

One synthesis drives every map: the search matches an appearance vector (base colour and, when the
material has one, its height map), and every map is then read through the same source coordinates
when baking (bake.bake_material). Maps keep their bit depth and are resampled to the base colour's
size, so one set of coordinates (base colour pixels) addresses them all."""
from __future__ import annotations

import os
import re

import numpy as np

from ._validate import as_image
from .image_io import ImageFile, read_image
from .limits import DEFAULT_HEIGHT_WEIGHT

# Map names as the API and the baked files spell them; base_color and normal have 3 channels, every
# other map (these and any extra) 1.
MAP_NAMES = ("base_color", "roughness", "metallic", "normal", "height", "ao")
COLOUR_MAPS = ("base_color", "normal")
NORMAL_CONVENTIONS = ("gl", "dx")
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".bmp", ".tga", ".webp")

# How map files are named: ambientCG (<Asset>_<res>-<FMT>_<Map>) and Poly Haven (<asset>_<map>_<res>)
# and their common variants. A file's kind is the key found last in its name (the asset's own name
# comes first and may hold a key: "metal_plate_diff_1k" is a base colour).
FILE_KEYS = {
    "base_color": ("color", "colour", "basecolor", "base_color", "diff", "diffuse", "albedo", "col"),
    "roughness": ("roughness", "rough"),
    "metallic": ("metalness", "metallic", "metal"),
    "normal_gl": ("normalgl", "normal_gl", "nor_gl", "nrm_gl", "normal_opengl"),
    "normal_dx": ("normaldx", "normal_dx", "nor_dx", "nrm_dx", "normal_directx"),
    "normal": ("normal", "nor", "nrm"),
    "height": ("displacement", "disp", "height"),
    "ao": ("ambientocclusion", "ambient_occlusion", "ao", "occlusion"),
    "arm": ("arm",),  # packed: ambient occlusion, roughness, metalness in R, G, B (Poly Haven)
    "opacity": ("opacity", "alpha"),
    "emission": ("emission", "emissive"),
    "specular": ("specular",),
}
ASPECT_TOLERANCE = 0.01  # maps whose width / height differ from the base colour's by more do not align


def _file_kind(stem):
    stem = stem.lower()
    best, at = None, -1
    for kind, keys in FILE_KEYS.items():
        for key in keys:
            for match in re.finditer(r"(?:^|[_\-. ])" + re.escape(key) + r"(?=$|[_\-. ])", stem):
                start = match.start() + (0 if match.start() == 0 else 1)
                # The later match wins; at one place the longer key ("nor_gl" over "nor").
                if start > at or start == at and len(key) > len(best[1]):
                    best, at = (kind, key), start
    return None if best is None else best[0]


class Material:
    """The maps of one material, aligned.

    maps: name -> (H, W, C) float32 at the base colour's size, values in [0, 1] as stored (the normal
        map as colour in the OpenGL convention, Y up: DirectX maps are converted on load);
    bit_depths: name -> 8, 16 or 32 (float) as read; sizes: name -> (width, height) as read;
    paths: name -> file or None; normal_convention: "gl" or "dx" as given (None without a normal map);
    notes: what loading did (resampled maps, unpacked ARM, ignored files)."""

    def __init__(self, maps, bit_depths, sizes, paths, normal_convention=None, notes=(), name=None):
        self.maps = maps
        self.bit_depths = bit_depths
        self.sizes = sizes
        self.paths = paths
        self.normal_convention = normal_convention
        self.notes = list(notes)
        self.name = name

    @property
    def base_color(self):
        return self.maps["base_color"]

    @property
    def size(self):
        """(width, height) of the base colour, the size every map has here."""
        return self.base_color.shape[1], self.base_color.shape[0]

    def __repr__(self):
        listed = ", ".join(f"{k} {self.bit_depths[k]}-bit" for k in self.maps)
        return f"<surfsynth.Material {self.name or ''} {self.size[0]}x{self.size[1]}: {listed}>"


def _read(name, value):
    """(pixels float32 H x W x C, bit depth, path or None) of one map given as a file, an ImageFile
    (read elsewhere, e.g. by Blender) or an array."""
    if isinstance(value, ImageFile):
        pixels, _, _ = _read(name, value.pixels)
        return pixels, value.bit_depth, value.path
    if isinstance(value, (str, os.PathLike)):
        try:
            image = read_image(value)
        except ValueError as exc:
            raise ValueError(f"material map {name!r}: {exc}") from None
        return image.pixels, image.bit_depth, os.fspath(value)
    array = np.asarray(value)
    if array.dtype == object or array.dtype.kind not in "uif":
        raise TypeError(f"material map {name!r} must be an image file path or a numeric array, "
                        f"got {type(value).__name__}")
    bits = 8 if array.dtype == np.uint8 else 16 if array.dtype == np.uint16 else 32
    try:
        pixels = as_image(array, name=f"material map {name!r}")
    except (ValueError, TypeError) as exc:
        raise type(exc)(str(exc)) from None
    return pixels, bits, None


def _channels_for(name, pixels):
    """base_color and normal as 3 channels (grey repeated, alpha dropped), scalar maps as 1 (the
    mean of colour channels: greyscale maps are often saved as RGB)."""
    c = pixels.shape[2]
    if name in COLOUR_MAPS:
        if c >= 3:
            return pixels[:, :, :3]
        if name == "normal":
            raise ValueError(f"material map 'normal' must have 3 channels (RGB), got {c}")
        return np.repeat(pixels[:, :, :1], 3, axis=2)
    if c == 1:
        return pixels
    colour = pixels[:, :, :3] if c >= 3 else pixels[:, :, :1]
    return colour.mean(axis=2, keepdims=True, dtype=np.float64).astype(np.float32)


def _resampling_weights(n_in, n_out):
    """(n_out, n_in) weights of a tent filter as wide as one output pixel when shrinking (an area
    average without aliasing) and one input pixel when enlarging (bilinear), rows summing to 1."""
    scale = n_in / n_out
    support = max(1.0, scale)
    centres = (np.arange(n_out) + 0.5) * scale - 0.5  # output pixel centres in input pixel units
    distance = np.abs(np.arange(n_in)[None, :] - centres[:, None]) / support
    weights = np.clip(1.0 - distance, 0.0, None)
    weights[weights.sum(axis=1) == 0, :] = 0  # cannot happen with support >= 1; kept for safety
    return weights / weights.sum(axis=1, keepdims=True)


def _resample(pixels, width, height):
    """pixels resampled to width x height in float (no 8-bit step, so 16-bit maps keep their levels)."""
    h, w, c = pixels.shape
    rows = _resampling_weights(h, height).astype(np.float32)
    columns = _resampling_weights(w, width).astype(np.float32)
    # Two matrix products (BLAS), rows then columns; float32 holds 16-bit levels exactly enough.
    out = (rows @ pixels.reshape(h, w * c)).reshape(height, w, c)
    out = (columns @ out.transpose(1, 0, 2).reshape(w, height * c)).reshape(width, height, c)
    return np.ascontiguousarray(out.transpose(1, 0, 2))


def find_material_maps(folder):
    """The maps of a material folder: ({kind: path}, notes). Kinds are the keys of FILE_KEYS
    ("normal_gl", "normal_dx" and "normal" for normal maps, "arm" for packed ones, as load_material's
    mapping takes them); image files that are not maps are named in the notes, and when both normal
    conventions are present (ambientCG ships both) the OpenGL one is kept. Raises ValueError for a
    missing folder or two files of one kind."""
    folder = os.fspath(folder)
    if not os.path.isdir(folder):
        raise ValueError(f"material: {folder} is not a folder (give a folder of maps or a mapping)")
    found, ignored, notes = {}, [], []
    for entry in sorted(os.listdir(folder)):
        path = os.path.join(folder, entry)
        stem, ext = os.path.splitext(entry)
        if not os.path.isfile(path) or ext.lower() not in IMAGE_EXTENSIONS:
            continue
        kind = _file_kind(stem)
        if kind is None:
            ignored.append(entry)
            continue
        if kind in found:
            raise ValueError(f"material folder {folder}: two {kind} maps, {os.path.basename(found[kind])} and "
                             f"{entry}: keep one, or pass the maps as a mapping")
        found[kind] = path
    if ignored:
        notes.append(f"not maps (ignored): {', '.join(ignored)}")
    if "normal_gl" in found and "normal_dx" in found:  # GL needs no conversion
        notes.append(f"normal map: {os.path.basename(found.pop('normal_dx'))} ignored, the OpenGL one is used")
    return found, notes


def load_material(folder_or_mapping, normal_convention=None, name=None):
    """Loads the maps of one material: a Material.

    folder_or_mapping: a folder of map files named the ambientCG way (*_Color, *_Roughness,
        *_NormalGL, *_NormalDX, *_Displacement, *_Metalness, *_AmbientOcclusion) or the Poly Haven
        way (*_diff, *_rough, *_nor_gl, *_nor_dx, *_disp, *_metal, *_ao, the packed *_arm), or a
        mapping {"base_color": path_or_array, "roughness": ..., "metallic": ..., "normal_gl" (or
        "normal_dx", or "normal" with normal_convention): ..., "height": ..., "ao": ..., "arm": ...,
        and any extra scalar map by its name}. Values: file paths, ImageFile (pixels with their bit
        depth) or arrays (uint8, uint16 or float, H x W or H x W x C).
    normal_convention: "gl" or "dx" for a normal map whose name does not say it.
    Every map keeps its bit depth (8 or 16-bit PNG, float EXR); maps of another size than the base
    colour are resampled to it; maps whose aspect differs, a missing base colour, an unreadable map
    or an unknown normal convention raise ValueError naming the map."""
    notes = []
    if isinstance(folder_or_mapping, Material):
        return folder_or_mapping
    if isinstance(folder_or_mapping, (str, os.PathLike)):
        folder = os.fspath(folder_or_mapping)
        sources, notes = find_material_maps(folder)
        name = name or os.path.basename(os.path.normpath(folder))
        where = f"material folder {folder}"
    elif isinstance(folder_or_mapping, dict):
        sources = dict(folder_or_mapping)
        where = "material"
    else:
        raise TypeError(f"material must be a folder or a mapping of map names, got {type(folder_or_mapping).__name__}")

    for key in list(sources):
        if not isinstance(key, str) or not re.fullmatch(r"[a-z][a-z0-9_]*", key):
            raise ValueError(f"material map name {key!r}: use lower-case letters, digits and underscores")
    normals = [k for k in ("normal", "normal_gl", "normal_dx") if k in sources]
    if len(normals) > 1:
        raise ValueError(f"{where}: more than one normal map ({', '.join(normals)}): give one")
    convention = None
    if normals:
        key = normals[0]
        convention = key[len("normal_"):] if key != "normal" else normal_convention
        if convention not in NORMAL_CONVENTIONS:
            raise ValueError(f"material map {key!r}: unknown normal map convention {convention!r}; name the map "
                             f"normal_gl or normal_dx (files *_NormalGL / *_nor_gl, *_NormalDX / *_nor_dx) or pass "
                             f"normal_convention='gl' or 'dx'")
        sources["normal"] = sources.pop(key)
    elif normal_convention is not None and normal_convention not in NORMAL_CONVENTIONS:
        raise ValueError(f"normal_convention must be 'gl' or 'dx', got {normal_convention!r}")
    if "base_color" not in sources:
        raise ValueError(f"{where}: no base colour map (base_color; files *_Color, *_diff, *_albedo)")

    maps, bits, sizes, paths = {}, {}, {}, {}
    for key, value in sources.items():
        pixels, depth, path = _read(key, value)
        bits[key], sizes[key], paths[key] = depth, (pixels.shape[1], pixels.shape[0]), path
        maps[key] = pixels
    base = maps["base_color"]
    # An alpha channel that is not all opaque is the material's opacity (Blender gives every image one).
    if base.shape[2] in (2, 4) and "opacity" not in maps and np.any(base[:, :, -1] < 1.0):
        maps["opacity"], bits["opacity"] = base[:, :, -1:], bits["base_color"]
        sizes["opacity"], paths["opacity"] = sizes["base_color"], paths["base_color"]
    if "arm" in maps:
        arm = maps.pop("arm")
        if arm.shape[2] < 3:
            raise ValueError("material map 'arm' must have 3 channels (occlusion, roughness, metalness)")
        unpacked = [k for k, c in (("ao", 0), ("roughness", 1), ("metallic", 2)) if k not in maps]
        for k, c in (("ao", 0), ("roughness", 1), ("metallic", 2)):
            if k in unpacked:
                maps[k] = arm[:, :, c:c + 1]
                bits[k], sizes[k], paths[k] = bits["arm"], sizes["arm"], paths["arm"]
        for table in (bits, sizes, paths):
            table.pop("arm")
        notes.append(f"arm map unpacked into {', '.join(unpacked) or 'nothing (each map was given)'}")

    width, height = sizes["base_color"]
    for key in list(maps):
        pixels = _channels_for(key, maps[key])
        w, h = pixels.shape[1], pixels.shape[0]
        if (w, h) != (width, height):
            if abs(w / h - width / height) > ASPECT_TOLERANCE * width / height:
                raise ValueError(f"material map {key!r} is {w} x {h}, the base colour {width} x {height}: "
                                 f"the maps do not align (different aspect)")
            pixels = _resample(pixels, width, height)
            notes.append(f"{key} resampled from {w} x {h} to the base colour's {width} x {height}")
        maps[key] = np.ascontiguousarray(pixels, dtype=np.float32)
    if convention == "dx":  # DirectX normal maps point green down: flip to OpenGL's
        maps["normal"] = maps["normal"].copy()
        maps["normal"][:, :, 1] = 1.0 - maps["normal"][:, :, 1]
        notes.append("normal map converted from DirectX (green down) to OpenGL (green up)")
    ordered = {k: maps[k] for k in (*MAP_NAMES, *sorted(set(maps) - set(MAP_NAMES))) if k in maps}
    return Material(ordered, bits, sizes, paths, convention, notes, name)


# --- matching on an appearance vector -----------------------------------------------------------------------

class Appearance:
    """The space the search matches in for a material: base colour plus weighted height, turned by
    PCA into its three strongest directions (the core matches three channels; Lefebvre and Hoppe 2006
    match a PCA-reduced appearance space the same way). Distances there are the four-channel
    distances less the weakest direction, whose share of the variance is `dropped`."""

    def __init__(self, mean, basis, height_weight, height_scale, dropped, colour_range):
        self.mean = mean              # (4,) mean of (R, G, B, scaled height)
        self.basis = basis            # (4, 3) orthogonal columns, strongest first, of one common length
                                      # that brings the sample's values into [0, 1] around 0.5
        self.height_weight = height_weight
        self.height_scale = height_scale  # height values are multiplied by this before the PCA
        self.dropped = dropped
        self.colour_range = colour_range  # (lowest, highest) of the base colour, per channel

    def project(self, material):
        x = _appearance_features(material, self.height_scale)
        return np.ascontiguousarray((x - self.mean) @ self.basis + 0.5, dtype=np.float32)

    def colours(self, values):
        """Base colours (N, 3) of appearance values (N, 3): the PCA's reconstruction."""
        # The basis columns are orthogonal with one common length: its inverse is basis.T / length^2.
        length2 = float(np.sum(self.basis[:, 0] ** 2))
        rgb = (np.asarray(values, dtype=np.float64) - 0.5) @ self.basis[:3].T / length2 + self.mean[:3]
        # The dropped direction can push a colour a little past the sample's range: keep it inside.
        return np.ascontiguousarray(np.clip(rgb, self.colour_range[0], self.colour_range[1]), dtype=np.float32)


def _appearance_features(material, height_scale):
    colour = material.base_color.astype(np.float64)
    height = material.maps["height"][:, :, :1].astype(np.float64)
    return np.concatenate([colour, height * height_scale], axis=2)


def appearance(material, height_weight=DEFAULT_HEIGHT_WEIGHT):
    """The Appearance of a material, or None when it has no height map or the weight is 0 (then the
    search matches base colour alone, exactly as for an image). height_weight: the height channel's
    standard deviation relative to the base colour channels' (1 = as strong as an average colour
    channel)."""
    if "height" not in material.maps or height_weight == 0:
        return None
    colour = material.base_color.reshape(-1, 3).astype(np.float64)
    height = material.maps["height"].reshape(-1).astype(np.float64)
    colour_sd = float(np.sqrt(colour.var(axis=0).mean()))
    height_sd = float(height.std())
    if not height_sd > 0 or not colour_sd > 0:
        return None
    scale = height_weight * colour_sd / height_sd
    x = np.concatenate([colour, height[:, None] * scale], axis=1)
    mean = x.mean(axis=0)
    values, vectors = np.linalg.eigh(np.cov(x - mean, rowvar=False))
    order = np.argsort(values)[::-1]
    values, vectors = values[order], vectors[:, order]
    dropped = float(values[3] / values.sum()) if values.sum() > 0 else 0.0
    basis = vectors[:, :3]
    # One factor for all three directions (distances keep their ratios, so the matching is the same)
    # that keeps the sample's appearance values in [0, 1], as an image's.
    reach = float(np.abs((x - mean) @ basis).max())
    basis = basis * (0.5 / reach if reach > 0 else 1.0)
    return Appearance(mean, basis, height_weight, scale, dropped, (colour.min(axis=0), colour.max(axis=0)))
