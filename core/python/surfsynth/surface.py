"""The surface side: remeshing into a near-equilateral, 2-colourable base (§4.2) and the
butterfly-subdivided surface hierarchy on it (§4.3). Thin validating wrappers over ``_core``."""
from __future__ import annotations

import numpy as np

from . import _core
from ._validate import check_choice, check_int, check_levels, mesh_arrays, options_copy
from .limits import DEFAULT_FEATURE_ANGLE, DEFAULT_LEVELS, MAX_REMESH_FACES, MAX_SEED, MIN_BASE_FACES, REMESH_TUNING
from .hierarchy import HierarchyView

RemeshOptions = _core.RemeshOptions
# The remesher's table (remesh.hpp kRemeshFields): name -> (kind, lowest, highest, choices, default, doc).
REMESH_FIELDS = {name: (kind, lowest, highest, choices, default, doc)
                 for name, kind, lowest, highest, choices, default, doc, _ in RemeshOptions.FIELDS}
TWO_COLOURABLE_MODES = REMESH_FIELDS["two_colourable"][3]
FEATURE_MODES = REMESH_FIELDS["features"][3]


class RemeshResult:
    """A remeshed surface.

    vertices (V, 3) float64; faces (F, 3) int32, counter-clockwise like the input; parity None or an
    (F,) uint8 array of 0/1 with edge-adjacent faces different (the black/white 2-colouring; ``colors``
    is the same array under its older name); feature_edges (E, 2) int32 vertex
    pairs on the kept feature lines, corners (C,) int32 vertices; stats a dict (see remesh());
    notes a list of strings (input repairs, what could not be done)."""

    def __init__(self, native):
        self.vertices = native["vertices"]
        self.faces = native["faces"]
        self.parity = native["parity"]
        self.colors = self.parity  # the older name (kept: callers rely on it); "colour" now means RGB only
        self.feature_edges = native["feature_edges"]
        self.corners = native["corners"]
        self.stats = dict(native["stats"])
        self.notes = list(native["notes"])

    def __repr__(self):
        s = self.stats
        return (f"RemeshResult({len(self.faces)} faces, genus {s['genus_out']}, "
                f"{s['boundary_loops_out']} boundary loops, two_colourable={s['two_colourable']})")


def _seed(seed):
    return check_int("seed", seed, 0, MAX_SEED)


class RepairResult:
    """A mesh as the remesher takes it in: vertices (V, 3) float64, faces (F, 3) int32 (manifold,
    consistently oriented, only referenced vertices), input_vertex (V,) int32 (the caller's vertex
    each stands for: welded vertices share one, split vertices appear once per fan), repairs (counts
    of each kind), notes (one line per repair)."""

    def __init__(self, native):
        self.vertices = native["vertices"]
        self.faces = native["faces"]
        self.input_vertex = native["input_vertex"]
        self.repairs = dict(native["repairs"])
        self.notes = list(native["notes"])


def repair_mesh(vertices, faces, repair=True):
    """What remesh() makes of a messy mesh before remeshing it (see remesh(repair=...)), on its own:
    a RepairResult. Raises ValueError for what cannot be repaired."""
    v, f = mesh_arrays(vertices, faces)
    return RepairResult(_core.repair_mesh(v, f, _check_repair(repair)))


def zip_seams(vertices, faces):
    """Closes split seams: a boundary edge whose two end positions are exactly those of another boundary
    edge running the other way (Blender meshes split for UV seams or sharp edges, PLY files) is merged
    with it; vertices that merely touch elsewhere stay apart. The arrays given are not modified.
    Returns (vertices (V', 3) float64, faces (F', 3) int64, number of vertices merged, new index of
    every vertex (V,) int64); faces that lost a corner are dropped."""
    v, f = mesh_arrays(vertices, faces)
    zipped, renumbered_faces, merged, new_index = _core.zip_seams(v, f)
    return zipped, renumbered_faces.astype(np.int64), int(merged), new_index.astype(np.int64)


def _feature_arguments(features, feature_angle, feature_edges, vertex_count):
    """Checked (features, feature_angle, feature_edges or None) for the core."""
    check_choice("features", features, FEATURE_MODES)
    if feature_angle is None:
        feature_angle = DEFAULT_FEATURE_ANGLE
    if isinstance(feature_angle, bool) or not isinstance(feature_angle, (int, float, np.integer, np.floating)):
        raise TypeError(f"feature_angle must be a number of degrees, got {feature_angle!r}")
    feature_angle = float(feature_angle)
    if not 0.0 < feature_angle < 180.0:
        raise ValueError(f"feature_angle must be in (0, 180) degrees, got {feature_angle}")
    if feature_edges is None:
        return features, feature_angle, None
    try:
        e = np.asarray(feature_edges)
    except Exception as exc:
        raise ValueError(f"feature_edges must be an (E, 2) integer array of vertex pairs: {exc}") from exc
    if e.size == 0:
        return features, feature_angle, None
    if e.dtype == object or e.dtype.kind not in "iu" or e.ndim != 2 or e.shape[1] != 2:
        raise ValueError(f"feature_edges must be an (E, 2) integer array of vertex pairs, got shape {e.shape} "
                         f"dtype {e.dtype}")
    bad = np.flatnonzero((e < 0).any(axis=1) | (e >= vertex_count).any(axis=1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"feature_edges[{i}] = ({int(e[i, 0])}, {int(e[i, 1])}) refers to a vertex outside "
                         f"0..{vertex_count - 1}")
    return features, feature_angle, np.ascontiguousarray(e, dtype=np.int64)


def _check_repair(repair):
    if not isinstance(repair, bool):
        raise TypeError(f"repair must be True or False, got {repair!r}")
    return repair


def remesh(vertices, faces, target_faces, seed=0, two_colourable="auto", tuning=None, repair=True, features="auto",
           feature_angle=None, feature_edges=None, options=None):
    """Remeshes a triangle mesh into about ``target_faces`` near-equilateral, near-uniform faces with
    the input's topology (components, genus, boundary loops) and its vertices on the input surface.

    two_colourable: "auto" aims for a face 2-colourable result (always reached on genus 0, with or
    without boundary; tried and reported on higher genus); "off" gives the plain isotropic remesh.
    Returns a RemeshResult; ``stats`` holds the valence histograms (interior, boundary),
    valence6_fraction, min_angle_deg, angle_p1_deg, area_cv, components/genus/boundary_loops _in and
    _out, hausdorff_rel and hausdorff_mean_rel (relative to the input's bounding-box diagonal),
    hausdorff_at (the point, on the input or the result, where the Hausdorff distance is reached),
    two_colourable, face_count and seconds. ``notes`` says what was repaired and what could not be
    done, e.g. "lost detail: ..." with the place when the result is more than 2% of the diagonal away.
    ``tuning`` (for experiments) overrides remesher knobs by name: iterations, attempts, refine_steps,
    relax_iterations, fit_iterations, parity_weight, feature_attempts (types and ranges in
    ``REMESH_TUNING``).
    repair (default True): messy input is repaired where the repair is unambiguous, each repair noted
    and counted in stats["repairs"]: coincident vertices welded (within 1e-6 of the bounding-box
    diagonal), faces without area or repeating another dropped, non-manifold edges and vertices split
    into manifold pieces, orientation made consistent. False: such input is an error (the strict
    check). NaN coordinates, indices out of range, non-orientable pieces and an empty result are
    errors either way. The input arrays are never modified.
    features: feature lines (creases) kept sharp. "auto" (default): edges whose faces meet at more than
    ``feature_angle`` degrees (default 40) between their normals, plus ``feature_edges``; "edges": only
    ``feature_edges`` (an (E, 2) array of vertex pairs of this mesh that share a face edge, e.g. the
    edges a user marked sharp); "off": none (every crease is smoothed like the rest). A feature vertex
    of the result moves only along its line and corners (where lines meet, end, turn by more than 40
    degrees or reach the boundary) stay where they are; the result's lines are ``feature_edges`` and
    ``corners``, counted in stats feature_edges_in / feature_edges_out / corners_in / corners_out
    (corners_out: input corners kept at their place).
    options: a surfsynth.RemeshOptions whose tuning knobs (RemeshOptions.FIELDS) the run starts from;
    the arguments above set the rest.
    Raises ValueError for an invalid mesh or argument."""
    v, f = mesh_arrays(vertices, faces)
    target_faces = check_int("target_faces", target_faces, MIN_BASE_FACES, MAX_REMESH_FACES)
    options, feature_edges = _remesh_options(len(v), target_faces, seed, two_colourable, repair, features,
                                             feature_angle, feature_edges, tuning, options)
    return RemeshResult(_core.remesh(v, f, options, feature_edges))


def _remesh_options(vertex_count, target_faces, seed, two_colourable, repair, features, feature_angle, feature_edges,
                    tuning=None, options=None):
    """A checked RemeshOptions (a copy of `options`, None: the defaults) and the checked feature edges."""
    out = options_copy(RemeshOptions, options)
    features, feature_angle, feature_edges = _feature_arguments(features, feature_angle, feature_edges, vertex_count)
    out.target_faces, out.seed = target_faces, _seed(seed)
    out.two_colourable = check_choice("two_colourable", two_colourable, TWO_COLOURABLE_MODES)
    out.repair, out.features, out.feature_angle = _check_repair(repair), features, feature_angle
    for name, value in dict(tuning or {}).items():
        if name not in REMESH_TUNING:
            raise ValueError(f'unknown remesh tuning key "{name}" (known: {", ".join(REMESH_TUNING)})')
        kind = REMESH_TUNING[name][0]
        setattr(out, name, check_int(name, value) if kind == "int" else float(value))
    out.check()
    return out, feature_edges


def surface_hierarchy(vertices, faces, levels=DEFAULT_LEVELS, base_faces=2000, seed=0, two_colourable="auto", repair=True,
                      features="auto", feature_angle=None, feature_edges=None):
    """The synthesis-side hierarchy: remesh to ``base_faces`` faces (level 0), then ``levels - 1``
    modified-butterfly subdivisions. Returns a HierarchyView (the same type as the analysis side)
    with an extra attribute ``remesh``: the RemeshResult of the base. repair, features, feature_angle,
    feature_edges: as for remesh(); the subdivision keeps the feature lines as creases (the 4-point
    rule along them, corners interpolated), so every level has the same sharp edges
    (``view.crease_edges(k)``)."""
    return surface_hierarchy_of_arrays(*mesh_arrays(vertices, faces), levels=levels, base_faces=base_faces,
                                       seed=seed, two_colourable=two_colourable, repair=repair, features=features,
                                       feature_angle=feature_angle, feature_edges=feature_edges)


def surface_hierarchy_of_arrays(v, f, levels, base_faces, seed, two_colourable, repair, features, feature_angle,
                                feature_edges):
    """surface_hierarchy() on arrays mesh_arrays() has converted (synthesize converts them once)."""
    levels = check_levels(levels)
    # The int64 the core takes; base_faces x 4^(K-1) against the finest-face limit is the core's check.
    base_faces = check_int("base_faces", base_faces, MIN_BASE_FACES, 2**63 - 1)
    options, feature_edges = _remesh_options(len(v), base_faces, seed, two_colourable, repair, features,
                                             feature_angle, feature_edges)
    native, base = _core.build_surface_hierarchy(v, f, levels, options, feature_edges)
    view = HierarchyView(native)
    view.remesh = RemeshResult(base)
    return view
