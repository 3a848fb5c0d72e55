"""Coarse-to-fine synthesis on a surface (§5, Algorithm 1) and its Python-facing result."""
from __future__ import annotations

import math
import numbers
import time
from types import SimpleNamespace

import numpy as np

from . import _core
from ._validate import as_image, check_choice, check_int, check_levels, mesh_arrays, options_copy
from .analysis import AnalysisPyramid
from .estimate import check_fits
from .hierarchy import HierarchyView
from .limits import (COHERENT_FACE_BUDGET, DEFAULT_HEIGHT_WEIGHT, DEFAULT_LEVELS, DEFAULT_SCALE, DEFAULT_SEARCH,
                     MAX_FINEST_FACES, MAX_HEIGHT_WEIGHT, MAX_SEED, MAX_THREADS, MIN_BASE_FACES, MIN_SCALED_BASE_FACES,
                     default_max_size)
from .material import Material, appearance
from .progress import native_progress, report as report_progress

Cancelled = _core.Cancelled
Cancelled.__doc__ = "Raised when the progress callback returned False; nothing half-made is returned."

SynthesisOptions = _core.SynthesisOptions
# The options' table (synthesis_options.hpp): name -> (kind, lowest, highest, choices, default, doc).
OPTION_FIELDS = {name: (kind, lowest, highest, choices, default, doc)
                 for name, kind, lowest, highest, choices, default, doc, _ in SynthesisOptions.FIELDS}
SAMPLING_MODES = OPTION_FIELDS["sampling"][3]
SEARCH_MODES = OPTION_FIELDS["search"][3]
CONTINUATIONS = OPTION_FIELDS["continuation"][3]
DEFAULT_CONTINUATION = OPTION_FIELDS["continuation"][4]
UPSAMPLE_CHOICES = ("auto", "paper", "centre")


class SynthesisResult:
    """The synthesized texture: one colour per face of the finest surface level.

    vertices (V, 3) float64, faces (F, 3) int32: the finest level of the surface hierarchy;
    face_colors (F, 3) float32 in the sample's colour encoding (usually sRGB, [0, 1]);
    source (F,) int32: the analysis face each finest face copied (grid * F_A + face);
    rotation (F,) int8: the winning rotation (0, 1, 2 = 0, 120, 240 degrees);
    source_coords (F, 3, 2) float32: where each corner of each finest face reads in the input sample
        image as given (pixels, x right, y down, origin at the top-left corner);
    sample_image: the input sample as given (H, W, C) float32, what bake_texture reads (a material's
        base colour);
    material: the Material synthesized (None for an image): bake_material reads its maps;
    appearance: the material's Appearance (base colour + height) the search matched in, or None;
    face_appearance (F, 3) float32: the synthesized values in the space the search matched (the
        colours themselves unless a material's height took part);
    feature_edges (E, 2) int32: the finest level's crease edges (its sharp feature lines), each once;
    stats: seconds per stage, candidate counts, modes, coherence, notes and warnings;
    uv_target: the (vertices, faces, uvs) bake target whose texel grid the copies were turned to, or
        None: bake_texture and bake_material bake to it when given no target, whole sample pixels."""

    def __init__(self, hierarchy, analysis, native, stats, sample_image=None, material=None, appearance=None,
                 uv_target=None):
        self.hierarchy = hierarchy
        self.analysis = analysis
        self.vertices = hierarchy.vertices(-1)
        self.faces = hierarchy.faces(-1)
        self.feature_edges = hierarchy.crease_edges(-1)
        self.face_appearance = native["face_colors"]
        self.face_colors = appearance.colours(self.face_appearance) if appearance else self.face_appearance
        self.material = material
        self.appearance = appearance
        self.source = native["source"]
        self.rotation = native["rotation"]
        self.source_coords = native["source_coords"]
        self.sample_image = sample_image
        self.stats = stats
        self.uv_target = uv_target

    @property
    def upsample(self):
        return self.stats["upsample_mode"]


def _check_penalty_levels(penalty_levels, levels):
    if penalty_levels is None:
        return []
    try:
        items = list(penalty_levels)
    except TypeError:
        raise TypeError(f"penalty_levels must be None or a list of level indices, got {penalty_levels!r}") from None
    out = []
    for k in items:
        k = check_int("penalty_levels entry", k, 0, levels - 1)
        out.append(k)
    return sorted(set(out))


def _check_base(value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"penalty_base must be a number or a list of numbers, got {type(value).__name__}")
    if not math.isfinite(value) or value < 1.0:
        raise ValueError(f"penalty_base must be a finite number >= 1 (1 = no penalty), got {value}")
    return float(value)


def _check_penalty_bases(penalty_base, levels):
    """One base per level: a number applies to every level, a sequence gives each level its own."""
    if isinstance(penalty_base, numbers.Real) or isinstance(penalty_base, bool):
        return [_check_base(penalty_base)] * levels
    try:
        items = list(penalty_base)
    except TypeError:
        raise TypeError(f"penalty_base must be a number or a list of numbers, got {type(penalty_base).__name__}") from None
    if len(items) != levels:
        raise ValueError(f"penalty_base as a list needs one value per level ({levels}), got {len(items)}")
    return [_check_base(b) for b in items]


def _checked_option(name, value, levels):
    """One keyword of the options' table, checked the way its row says; returns (attribute, value)."""
    kind, lowest, highest, choices, _, _ = OPTION_FIELDS[name]
    if name == "penalty_base":  # a number, or one per level
        bases = _check_penalty_bases(value, levels)
        return ("penalty_base", bases[0]) if len(set(bases)) == 1 else ("penalty_bases", bases)
    if name == "threads":  # None: all cores (the core's 0)
        return name, 0 if value is None else check_int(name, value, 1, MAX_THREADS)
    if name == "seed":  # the exact integer range (the table's is a double)
        return name, check_int(name, value, 0, MAX_SEED)
    if kind == "choice":
        return name, check_choice(name, value, choices)
    if kind == "bool":
        return name, bool(value)
    if kind == "int":
        return name, check_int(name, value, int(lowest), int(highest))
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not lowest <= value <= highest:
        raise ValueError(f"{name} must be a number between {lowest:g} and {highest:g}, got {value!r}")
    return name, float(value)


def synthesis_options(options=None, levels=DEFAULT_LEVELS, **overrides):
    """A checked SynthesisOptions: a copy of `options` (None: the defaults) with `overrides` set by name,
    each checked as SynthesisOptions.FIELDS says (penalty_base may be one number per level of `levels`).
    Raises TypeError for an unknown name or a wrong type, ValueError for a value out of range."""
    out = options_copy(SynthesisOptions, options)
    if options is not None:
        out.penalty_bases, out.penalty_levels = list(options.penalty_bases), list(options.penalty_levels)
    for name, value in overrides.items():
        if name not in OPTION_FIELDS:
            raise TypeError(f"unknown synthesis option {name!r} (known: {', '.join(OPTION_FIELDS)})")
        attribute, checked = _checked_option(name, value, levels)
        if attribute == "penalty_base":
            out.penalty_bases = []
        setattr(out, attribute, checked)
    if out.penalty_bases and len(out.penalty_bases) != levels:
        raise ValueError(f"penalty_base as a list needs one value per level ({levels}), got {len(out.penalty_bases)}")
    out.check()
    return out


def _options_dict(options):
    """Every option of the table by name, as the stats report them."""
    return {name: getattr(options, name) for name in OPTION_FIELDS}


def _check_run(levels, penalty_levels, upsample, progress, uv_target, image, height_weight, options, overrides):
    """Every synthesis argument checked once, before any work; returns them converted, with the sample
    as (material or None, its Appearance or None, pixels)."""
    levels = check_levels(levels)
    options = synthesis_options(options, levels, **overrides)
    # The keyword, else the options object's own list (empty: every level).
    chosen = penalty_levels if penalty_levels is not None else (list(options.penalty_levels) or None)
    options.penalty_levels = _check_penalty_levels(chosen, levels)
    check_choice("upsample", upsample, UPSAMPLE_CHOICES)
    if progress is not None and not callable(progress):
        raise TypeError("progress must be None or a callable progress(stage, done, total) -> bool")
    material, space = _material_and_appearance(image, height_weight)
    return SimpleNamespace(
        levels=levels, options=options, upsample=upsample, progress=progress,
        uv_target=_checked_uv_target(uv_target), material=material, space=space,
        pixels=material.base_color if material else _sample(image).array)


def _checked_uv_target(uv_target):
    """uv_target: None or (target_vertices, target_faces, target_uvs) as bake_texture takes them;
    returned as contiguous arrays (or None)."""
    if uv_target is None:
        return None
    from .bake import _array
    if not isinstance(uv_target, (tuple, list)) or len(uv_target) != 3:
        raise TypeError("uv_target must be (target_vertices, target_faces, target_uvs), the bake target")
    vertices = _array(uv_target[0], "uv_target vertices", np.float64, (3,))
    faces = _array(uv_target[1], "uv_target faces", np.int64, (3,))  # range-checked before narrowing
    uvs = _array(uv_target[2], "uv_target uvs", np.float32, (3, 2))
    if len(uvs) != len(faces):
        raise ValueError(f"uv_target needs one (3, 2) UV entry per face: {len(uvs)} for {len(faces)} faces")
    if len(faces) == 0 or faces.min() < 0 or faces.max() >= len(vertices):
        raise ValueError(f"uv_target faces must be a non-empty array of vertices in 0..{len(vertices) - 1}")
    if not np.all(np.isfinite(vertices)) or not np.all(np.isfinite(uvs)):
        raise ValueError("uv_target contains NaN or infinite values")
    return vertices, faces.astype(np.int32), uvs


def synthesize_on_hierarchy(hierarchy, image, options=None, *, penalty_levels=None, upsample="auto", progress=None,
                            max_size=None, height_weight=None, uv_target=None, _debug_identity=False, _stats=None,
                            **overrides):
    """Synthesizes on an existing hierarchy (a HierarchyView: a surface, or a flat lattice for a
    plane). The sample gets as many levels as the hierarchy has. See synthesize() for the options."""
    if not isinstance(hierarchy, HierarchyView):
        raise TypeError("hierarchy must be a surfsynth.HierarchyView")
    o = _check_run(hierarchy.levels, penalty_levels, upsample, progress, uv_target, image, height_weight, options,
                   overrides)
    o.options.debug_identity = bool(_debug_identity)
    max_size = check_int("max_size", default_max_size(o.options.search) if max_size is None else max_size, 0)
    return _synthesize_checked(hierarchy, o, max_size, _stats)


def _synthesize_checked(hierarchy, o, max_size, _stats=None):
    """synthesize_on_hierarchy() on arguments _check_run() has checked."""
    levels, upsample, progress, uv_target, options = o.levels, o.upsample, o.progress, o.uv_target, o.options
    search, continuation, sampling = options.search, options.continuation, options.sampling
    penalty_levels = list(options.penalty_levels)
    penalty_base = list(options.penalty_bases) or [options.penalty_base] * levels
    material, space, pixels = o.material, o.space, o.pixels
    matched = space.project(material) if space else pixels
    stats = dict(_stats or {})
    seconds = stats.setdefault("seconds_by_stage", {})
    warnings = stats.setdefault("warnings", [])
    notes = stats.setdefault("notes", [])
    if upsample == "auto":
        upsample = "paper" if hierarchy.has_parity else "centre"
        if not hierarchy.has_parity:
            warnings.append("the base mesh is not 2-colourable: centre-child upsampling used")
    elif upsample == "paper" and not hierarchy.has_parity:
        raise ValueError("upsample='paper' needs a 2-colourable base mesh; use 'auto' or 'centre'")

    texel_axes = None
    if uv_target is not None:
        if search == "coherent" and continuation != "lattice":
            texel_axes = _core.texel_axes(hierarchy.native, *uv_target)
        else:  # exact picks and lattice corners have no copy frames to turn
            notes.append(f"uv_target unused: search={search!r}, continuation={continuation!r} copies at the "
                         "lattice's angles")
    t = time.perf_counter()
    report_progress(progress, "analysis", 0, 1)
    analysis = AnalysisPyramid(_core.analysis_pyramid(matched, levels, max_size, upsample))
    seconds["analysis"] = time.perf_counter() - t
    notes.extend(analysis.notes)
    report_progress(progress, "analysis", 1, 1)

    native = _core.synthesize(hierarchy.native, analysis.native, options, native_progress(progress), texel_axes)
    seconds["expand"] = native["seconds_expand"]
    seconds["sampling"] = native["seconds_sampling"]
    stats.update(
        upsample_mode=upsample,
        sampling=sampling,
        search=search,
        coherence=float(native["coherence"]),
        options=_options_dict(options),
        coherent_options=_options_dict(options) if search == "coherent" else None,
        **{name: [getattr(level, name) for level in native["levels"]]
           for name in ("evaluations", "continued", "coherence_sets", "exact_evaluations", "fine_evaluations",
                        "coarse_evaluations", "recomputed_queries", "wildcard_patterns", "wildcard_exhaustive")},
        level_stats=[level.as_dict() for level in native["levels"]],
        penalty_base=penalty_base,
        penalty_levels=penalty_levels or list(range(levels)),
        penalty_by_level=[b if (not penalty_levels or k in penalty_levels) and sampling == "penalized" else 1.0
                          for k, b in enumerate(penalty_base)],
        seed=options.seed,
        levels=levels,
        sample_size=analysis.size,
        face_counts=hierarchy.face_counts,
        finest_faces=hierarchy.face_counts[-1],
        candidates=[level.candidates for level in native["levels"]],
        wildcard_queries=[level.wildcard_queries for level in native["levels"]],
        seconds_by_level=[level.seconds for level in native["levels"]],
        seconds_index_by_level=[level.seconds_index for level in native["levels"]],
    )
    if material is not None:
        stats["material"] = {"name": material.name, "maps": list(material.maps),
                             "height_weight": space.height_weight if space else 0.0,
                             "appearance_dropped_variance": space.dropped if space else None}
        notes.extend(material.notes)
    stats["seconds_total"] = sum(seconds.values())
    return SynthesisResult(hierarchy, analysis, native, stats, sample_image=pixels, material=material,
                           appearance=space, uv_target=uv_target if texel_axes is not None else None)


def _material_and_appearance(image, height_weight):
    """(material or None, its Appearance or None) for a sample that may be a Material."""
    if not isinstance(image, Material):
        if height_weight is not None:
            raise ValueError("height_weight needs a material sample (surfsynth.load_material)")
        return None, None
    weight = DEFAULT_HEIGHT_WEIGHT if height_weight is None else height_weight
    if isinstance(weight, bool) or not isinstance(weight, numbers.Real) or not 0 <= weight <= MAX_HEIGHT_WEIGHT:
        raise ValueError(f"height_weight must be a number between 0 and {MAX_HEIGHT_WEIGHT:g}, got {height_weight!r}")
    return image, appearance(image, float(weight))


class _Pixels:
    """A sample image as_image() has already converted: not converted again."""

    def __init__(self, array):
        self.array = array


def _sample(image):
    """The sample converted once: a Material as it is, anything else as_image()'d into _Pixels."""
    return image if isinstance(image, (Material, _Pixels)) else _Pixels(as_image(image))


def _sample_shape(image):
    """(height, width) of a _sample() result."""
    return (image.base_color if isinstance(image, Material) else image.array).shape[:2]


def synthesize_plane(image, options=None, *, size=None, levels=DEFAULT_LEVELS, max_size=None, **arguments):
    """Synthesizes on a flat square of `size` finest rows (default: twice the sample's side), the
    2-D case used to look at results as images. The other arguments are synthesize_on_hierarchy()'s."""
    levels = check_levels(levels)
    chosen = synthesis_options(options, levels, **{k: v for k, v in arguments.items() if k in OPTION_FIELDS})
    if max_size is None:
        max_size = default_max_size(chosen.search)
    image = _sample(image)
    height, width = _sample_shape(image)
    m = _core.prepared_sample_size(height, width, levels, check_int("max_size", max_size, 0))
    size = 2 * m if size is None else check_int("size", size, 1 << (levels - 1), 1 << 14)
    finest = 3 * size * size // 2  # the lattice's finest level: 1.5 faces per row and column
    if finest > MAX_FINEST_FACES:
        raise ValueError(f"size {size} gives {finest:,} finest faces, more than the limit {MAX_FINEST_FACES:,}: "
                         f"lower size")
    if m >= _core.minimum_sample_size(levels):  # (a sample too small is the analysis's error, which names it)
        check_fits(max(1, finest // 4 ** (levels - 1)), levels, m, chosen.threads or None, chosen.search)
    plane = HierarchyView(_core.lattice_hierarchy(size, levels))
    result = synthesize_on_hierarchy(plane, image, options, max_size=max_size, **arguments)
    result.stats["plane_size"] = size
    return result


def base_faces_for_scale(vertices, faces, scale, sample_size, levels):
    """G0's face count for `scale` copies of the sample across the bounding-box diagonal.

    A finest surface face gets the area of a finest analysis face: one copy of the sample (side
    diagonal / scale) holds sqrt(3) m^2 finest faces, so the finest level needs
    sqrt(3) m^2 scale^2 area / diagonal^2 faces, and G0 a 4^(levels-1)-th of that."""
    return _faces_for_scale(_core.mesh_extent(*mesh_arrays(vertices, faces)), scale, sample_size, levels)


def _faces_for_scale(extent, scale, sample_size, levels):
    """base_faces_for_scale() from the mesh's (bounding-box diagonal, area)."""
    diagonal, area = extent
    if not diagonal > 0 or not area > 0:
        raise ValueError("the mesh has no extent (zero area or bounding box)")
    finest = math.sqrt(3.0) * sample_size**2 * scale**2 * area / diagonal**2
    return finest / 4 ** (levels - 1)


def _scaled_base_faces(extent, scale, sample_size, levels, sample_width=None):
    """G0's face count for a scale, or a ValueError naming the smallest useful scale (or the largest
    sample_width) when the scale asks for fewer base faces than the method can use."""
    wanted = _faces_for_scale(extent, scale, sample_size, levels)
    base_faces = int(round(wanted))
    if base_faces >= MIN_SCALED_BASE_FACES:
        return base_faces
    # base faces grow as scale^2: the smallest scale that rounds to MIN_SCALED_BASE_FACES faces
    smallest = scale * math.sqrt((MIN_SCALED_BASE_FACES - 0.5) / wanted) if wanted > 0 else math.inf
    fewer = f" or fewer levels than {levels}" if levels > 1 else ""
    if sample_width is not None:
        largest = sample_width * scale / smallest
        raise ValueError(f"sample_width {sample_width:g} makes the sample larger than the object can hold: it implies "
                         f"{wanted:.2g} base faces, below the {MIN_SCALED_BASE_FACES} the method needs; use "
                         f"sample_width <= {largest:.4g}{fewer}")
    raise ValueError(f"scale {scale:g} is too small for this mesh at levels={levels}: it implies {wanted:.2g} base "
                     f"faces, below the {MIN_SCALED_BASE_FACES} the method needs; use scale >= {smallest:.4g}{fewer}")


def scale_for_sample_width(vertices, faces, sample_width, sample_shape):
    """The scale (copies across the bounding-box diagonal) at which the sample's width measures
    sample_width scene units on the object. The analysed sample is the centre square of the image
    (side min(height, width)), so that square measures sample_width * side / width."""
    return _scale_for_width(_core.mesh_extent(*mesh_arrays(vertices, faces)), sample_width, sample_shape)


def _scale_for_width(extent, sample_width, sample_shape):
    """scale_for_sample_width() from the mesh's (bounding-box diagonal, area)."""
    if isinstance(sample_width, bool) or not isinstance(sample_width, numbers.Real):
        raise TypeError(f"sample_width must be a number (scene units), got {type(sample_width).__name__}")
    if not math.isfinite(sample_width) or sample_width <= 0:
        raise ValueError(f"sample_width must be a positive length in scene units, got {sample_width}")
    diagonal, _ = extent
    height, width = sample_shape
    side = float(sample_width) * min(height, width) / width
    return diagonal / side


def _plan(v, f, pixels_shape, levels, max_size, search, scale, base_faces, sample_width, face_budget, threads):
    """The sizes a synthesis gets: the prepared sample side, the base face count (from base_faces, scale
    or sample_width), the face budget's smaller analysis, and the forecast. Checks them, before any work."""
    max_size = check_int("max_size", default_max_size(search) if max_size is None else max_size, 0)
    m = _core.prepared_sample_size(pixels_shape[0], pixels_shape[1], levels, max_size)
    # The image would do but max_size cuts it below the minimum: name max_size, not the image.
    if min(pixels_shape) >= _core.minimum_sample_size(levels) and 0 < max_size < _core.minimum_sample_size(levels):
        raise ValueError(f"max_size {max_size} is below the smallest sample {_core.minimum_sample_size(levels)} px "
                         f"that levels={levels} needs (raise max_size or use fewer levels)")
    if m < _core.minimum_sample_size(levels):
        raise ValueError(f"image of {pixels_shape[1]} x {pixels_shape[0]} pixels is too small for levels={levels}: "
                         f"it needs at least {_core.minimum_sample_size(levels)} px")
    if sample_width is not None and (scale is not None or base_faces is not None):
        raise ValueError("give one of sample_width, scale and base_faces")
    extent = None  # (diagonal, area): measured once, when a scale or a sample width needs it
    if sample_width is not None:
        extent = _core.mesh_extent(v, f)
        scale = _scale_for_width(extent, sample_width, pixels_shape)
    if base_faces is None:
        if scale is None:
            scale = DEFAULT_SCALE
        if isinstance(scale, bool) or not isinstance(scale, numbers.Real):
            raise TypeError(f"scale must be a number, got {type(scale).__name__}")
        if not math.isfinite(scale) or scale <= 0:
            raise ValueError(f"scale must be a positive number (copies of the sample across the diagonal), got {scale}")
        extent = extent or _core.mesh_extent(v, f)
        base_faces = _scaled_base_faces(extent, float(scale), m, levels, sample_width)
    else:
        if scale is not None:
            raise ValueError("give either base_faces or scale, not both")
        base_faces = check_int("base_faces", base_faces, MIN_BASE_FACES)  # the finest-face limit below names it
    finest = base_faces * 4 ** (levels - 1)
    size_notes = []
    if face_budget is not None and search == "coherent" and scale is not None and finest > face_budget:
        # One finest face per analysed sample pixel: a large photo at this scale would need more faces
        # than the budget. Analyse it smaller; the bake still reads it at full resolution.
        step = 1 << (levels - 1)
        smaller = int(m * math.sqrt(face_budget / finest)) // step * step
        smaller = max(smaller, _core.minimum_sample_size(levels))
        fewer = int(round(_faces_for_scale(extent, float(scale), smaller, levels)))
        if smaller < m and fewer >= MIN_SCALED_BASE_FACES:  # (a base that small would not do: keep m)
            size_notes.append(f"sample analysed at {smaller} px (not {m}): at scale {scale:g} a {m} px sample needs "
                              f"{finest:,} finest faces, over the face budget of {face_budget:,}; the bake reads the "
                              f"full-resolution sample (face_budget=None keeps {m} px)")
            m, max_size, base_faces = smaller, smaller, fewer
            finest = base_faces * 4 ** (levels - 1)
    if finest > MAX_FINEST_FACES:
        raise ValueError(f"these settings imply {finest:,} finest faces (base_faces {base_faces:,} x 4^{levels - 1}); "
                         f"the limit is {MAX_FINEST_FACES:,}: lower scale or levels")

    forecast = check_fits(base_faces, levels, m, threads, search, len(f))  # refuses what would not fit in memory
    return {"sample_size": m, "max_size": max_size, "base_faces": base_faces, "finest_faces": finest,
            "scale": scale, "notes": size_notes, "seconds": forecast["seconds"], "memory_mb": forecast["memory_mb"],
            "estimate": forecast}


def plan(vertices, faces, sample_shape, levels=DEFAULT_LEVELS, max_size=None, search=DEFAULT_SEARCH, scale=None,
         base_faces=None, sample_width=None, face_budget=COHERENT_FACE_BUDGET, threads=None):
    """What synthesize() would do with these settings, before any work: {'sample_size' (the analysed
    side), 'max_size', 'base_faces', 'finest_faces', 'scale', 'notes', 'seconds', 'memory_mb'} (the
    time and memory forecast of surfsynth.estimate). sample_shape: the image's (height, width).
    Raises the ValueError synthesize() would raise for these sizes, the memory check included;
    'estimate' holds the whole forecast (with available_mb)."""
    levels = check_levels(levels)
    check_choice("search", search, SEARCH_MODES)
    threads = None if threads is None else check_int("threads", threads, 1, MAX_THREADS)
    if face_budget is not None:
        face_budget = check_int("face_budget", face_budget, 1)
    height, width = (check_int("sample_shape[0]", sample_shape[0], 1), check_int("sample_shape[1]", sample_shape[1], 1))
    v, f = mesh_arrays(vertices, faces)
    return _plan(v, f, (height, width), levels, max_size, search, scale, base_faces, sample_width, face_budget,
                 threads)


def synthesize(vertices, faces, image, options=None, *, levels=DEFAULT_LEVELS, base_faces=None, scale=None,
               penalty_levels=None, upsample="auto", progress=None, max_size=None, two_colourable="auto",
               face_budget=COHERENT_FACE_BUDGET, height_weight=None, sample_width=None, repair=True, features="auto",
               feature_angle=None, feature_edges=None, uv_target=None, **overrides):
    """Synthesizes the texture of a sample image on a triangle mesh.

    vertices: (V, 3) float array; faces: (F, 3) int array (counter-clockwise seen from outside).
    image: H x W x C array (uint8, uint16 or float, C = 1..4), an image file path, or a Material
        (surfsynth.load_material): then the search matches its base colour and, when it has one, its
        height map (height_weight), and bake_material bakes every map through the same coordinates.
    levels: K pyramid levels (the paper uses 4). base_faces: faces of the remeshed base G0; the
        finest level has base_faces * 4^(K-1). When None it is derived from `scale`: how many copies
        of the sample span the object's bounding-box diagonal (default 3).
    options: a surfsynth.SynthesisOptions (None: the defaults); any of its fields given as a keyword
        overrides it (synthesize(v, f, image, search="fast", seed=3)). The fields, their ranges and
        defaults are SynthesisOptions.FIELDS, listed under "Options" below.
    penalty_levels: the levels the count penalty applies to (None = all). upsample: "auto" (paper
        where the base is 2-colourable, else centre), "paper" or "centre".
    progress: progress(stage, done, total) called on this thread, stage a surfsynth.Stage (a str such as
        "level 1/3: sampling" with .name, .level and .levels; .fraction(done, total) says how far the
        run is); returning False cancels the run (raises surfsynth.Cancelled, nothing is returned).
    max_size: samples larger than this are downscaled (default 1024 for search="coherent", 128 for the
        exact searches; 0 keeps any size). two_colourable: "auto" or "off" (remeshing).
    height_weight: with a material that has a height map, the height channel's weight in the matching
        (its standard deviation relative to an average base colour channel's; default
        material.DEFAULT_HEIGHT_WEIGHT; 0 matches base colour alone).
    repair: messy meshes (non-manifold edges and vertices, coincident vertices, zero-area and duplicate
        faces) are repaired where the repair is unambiguous, each repair in the notes; False refuses
        them (see surfsynth.remesh).
    features, feature_angle, feature_edges: sharp feature lines kept as creases by the remeshing and
        the subdivision (see surfsynth.remesh; "off" rounds them like the rest). The texture runs
        across a crease as over a smooth fold: neighbourhoods and pyramids ignore them.
    uv_target: (target_vertices, target_faces, target_uvs), the UV layout the result will be baked to
        (bake_texture's target, in the same space as `vertices`). With search="coherent", patches are
        then turned so that the bake's texel rows run along the sample's pixel rows (unturned or a
        quarter turn), and a bake at about one texel per sample pixel copies whole sample pixels
        instead of resampling them: crisp. None: copies keep the angles the matching gives.
    sample_width: the sample's width on the object in scene units (the texel density as DCC tools
        set it), in place of scale or base_faces.
    face_budget: with search="coherent" and a scale, the sample is analysed smaller than max_size
        when the scale would ask for more finest faces than this (default 2,097,152, about half a
        minute on two cores; a note says so); the bake still reads the full-resolution sample.
        None: no budget.
    """
    from .surface import surface_hierarchy_of_arrays  # the surface side (remesh + butterfly)

    o = _check_run(levels, penalty_levels, upsample, progress, uv_target, image, height_weight, options, overrides)
    levels, seed, threads, search = o.levels, o.options.seed, o.options.threads, o.options.search
    if face_budget is not None:
        face_budget = check_int("face_budget", face_budget, 1)
    pixels_shape = o.pixels.shape[:2]
    v, f = mesh_arrays(vertices, faces)
    planned = _plan(v, f, pixels_shape, levels, max_size, search, scale, base_faces, sample_width, face_budget,
                    threads or None)
    base_faces, max_size, scale = planned["base_faces"], planned["max_size"], planned["scale"]
    stats = {"seconds_by_stage": {}, "notes": list(planned["notes"]), "warnings": [], "base_faces_requested": base_faces,
             "estimate": planned["estimate"], "scale": scale, "sample_width": sample_width}
    t = time.perf_counter()
    report_progress(progress, "remesh", 0, 1)
    hierarchy = surface_hierarchy_of_arrays(v, f, levels=levels, base_faces=base_faces, seed=seed, two_colourable=two_colourable,
                                  repair=repair, features=features, feature_angle=feature_angle,
                                  feature_edges=feature_edges)
    stats["seconds_by_stage"]["surface"] = time.perf_counter() - t
    remesh = getattr(hierarchy, "remesh", None)
    if remesh is not None:
        stats["remesh"] = remesh.stats
        stats["notes"].extend(remesh.notes)
    stats["base_faces"] = hierarchy.face_counts[0]
    report_progress(progress, "remesh", 1, 1)
    return _synthesize_checked(hierarchy, o, max_size, _stats=stats)


def _options_doc():
    """The "Options" section of the docs, from the core's table: one paragraph per field."""
    lines = ["", "    Options (SynthesisOptions fields, also accepted as keywords):"]
    for name, (kind, lowest, highest, choices, default, doc) in OPTION_FIELDS.items():
        span = (f"one of {', '.join(repr(c) for c in choices)}" if kind == "choice" else "True or False"
                if kind == "bool" else f"{lowest:g}..{highest:g}")
        if name == "threads":  # the package's None is the core's 0
            span, default = "None (all cores) or 1.." + str(MAX_THREADS), None
        if name == "seed":
            span = "0..2^64-1"
        lines.append(f"    {name} ({span}; default {default!r}): {doc}.")
    return "\n".join(lines) + "\n"


synthesize.__doc__ += _options_doc()
synthesize_on_hierarchy.__doc__ += _options_doc()
