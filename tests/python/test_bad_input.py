"""The bad-input matrix: one table of inputs a user might feed the Python API, each with
the entry point(s) it goes through and the expected outcome, either "works" (and what is checked) or
an exception type with a fragment of its message.

Rows that reach native code with odd data run in a subprocess (`isolated=True`), so that a segfault
or an abort fails that row instead of killing pytest. Every row also checks that the caller's
arrays come back unmodified. The same table runs from the command line for one row:
    SURFSYNTH_PYTHONPATH=build/python python3 tests/python/test_bad_input.py ROW_ID
which prints the outcome as JSON (that is what the subprocess does).

The Blender side (the operator and scripts/synthesize.py) is tests/blender/test_bad_input_blender.py.
"""
from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
if __name__ == "__main__":  # the subprocess: the same import path as conftest.py gives pytest
    sys.path.insert(0, os.environ.get("SURFSYNTH_PYTHONPATH", os.path.join(HERE, "..", "..", "build", "python")))
sys.path.insert(0, os.path.join(HERE, "..", "support"))  # also when run as the subprocess

import surfsynth  # noqa: E402
from surface_fixtures import moebius, sphere  # noqa: E402

# --- tiny inputs -----------------------------------------------------------------------------------------------

SMALL = dict(levels=2, base_faces=32, max_size=16)  # synthesize(): ~130 finest faces, well under a second
REMESH_FACES = 64


def octa():
    """A unit sphere of 32 faces (the octahedron refined once)."""
    return sphere(1)


def sample(size=16, seed=0):
    rng = np.random.default_rng(seed)
    return rng.random((size, size, 3)).astype(np.float32)


def one_triangle():
    return np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]])


def bowtie():
    """Two triangle fans (closed cones would be too big): two triangles sharing only vertex 0."""
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
    return v, np.array([[0, 1, 2], [0, 3, 4]])


def fin():
    """Three triangles on edge (0, 1): a non-manifold edge."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]], float)
    return v, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def with_faces(change):
    def make():
        v, f = octa()
        return v, change(f.copy(), v)
    return make


def with_vertices(change):
    def make():
        v, f = octa()
        return change(v.copy()), f
    return make


def flipped():
    v, f = octa()
    f = f.copy()
    f[::2] = f[::2, ::-1]  # every other face wound the other way
    return v, f


def unreferenced():
    v, f = octa()
    extra = np.array([[5.0, 5, 5], [np.nan, 0, 0]])  # a stray point and a NaN nobody uses
    return np.vstack([v, extra]), f


def two_sizes():
    """A unit sphere and one a thousandth its size, far apart."""
    v, f = octa()
    small = v * 1e-3 + np.array([3.0, 0, 0])
    return np.vstack([v, small]), np.vstack([f, f + len(v)])


def zero_area():
    v, f = octa()
    v = np.vstack([v, [[0.5, 0.5, 0.5]]])
    # a sliver whose third corner lies on the line through the first two
    v = np.vstack([v, [[2.0, 0, 0], [3.0, 0, 0], [4.0, 0, 0]]])
    n = len(v)
    return v, np.vstack([f, [[n - 3, n - 2, n - 1]]])


def sixteen_bit():
    ramp = np.linspace(0, 65535, 16 * 16).reshape(16, 16).astype(np.uint16)
    return np.stack([ramp, ramp[::-1], ramp.T], axis=2)


def png16(tmp):
    from PIL import Image
    path = os.path.join(tmp, "sample16.png")
    ramp = np.linspace(0, 65535, 16 * 16).reshape(16, 16).astype(np.uint16)
    Image.fromarray(ramp).save(path)
    return path


# --- the table -------------------------------------------------------------------------------------------------

@dataclass
class Row:
    id: str
    entry: str  # a name in ENTRIES
    make: Callable[..., tuple]  # -> (args, kwargs); gets a scratch folder
    raises: type | None = None  # the exception expected, None = works
    fragment: str = ""  # a part of its message (regex)
    check: Callable | None = None  # check(result, args, kwargs) for rows that work
    isolated: bool = False  # run in a subprocess
    what: str = ""  # the input in words, for the summary
    known_bug: str = ""  # a fault found and reported, not fixed yet: the row is expected to fail (strict xfail)


def _synth(args, kwargs):
    return surfsynth.synthesize(*args, **kwargs)


ENTRIES = {
    "synthesize": _synth,
    "remesh": lambda a, k: surfsynth.remesh(*a, **k),
    "surface_hierarchy": lambda a, k: surfsynth.surface_hierarchy(*a, **k),
    "analysis_pyramid": lambda a, k: surfsynth.analysis_pyramid(*a, **k),
    "synthesize_plane": lambda a, k: surfsynth.synthesize_plane(*a, **k),
    "bake": lambda a, k: surfsynth.bake(*a, **k),
    "estimate": lambda a, k: surfsynth.estimate(*a, **k),
}


def mesh_row(id, make_mesh, entry="remesh", options=None, **kw):
    def make(tmp):
        v, f = make_mesh()
        if entry == "synthesize":
            return (v, f, sample()), dict(SMALL, **(options or {}))
        if entry == "surface_hierarchy":
            return (v, f), dict(levels=2, base_faces=REMESH_FACES, **(options or {}))
        return (v, f, REMESH_FACES), dict(options or {})
    kw.setdefault("isolated", True)
    return Row(id, entry, make, **kw)


def image_row(id, make_image, entry="analysis_pyramid", levels=2, **kw):
    def make(tmp):
        image = make_image(tmp) if make_image.__code__.co_argcount else make_image()
        if entry == "synthesize_plane":
            return (image,), dict(levels=levels, max_size=16, size=16)
        return (image,), dict(levels=levels, max_size=16)
    kw.setdefault("isolated", True)
    return Row(id, entry, make, **kw)


def param_row(id, entry, overrides, **kw):
    """synthesize() / synthesize_plane() / remesh() on good data with one parameter changed."""
    def make(tmp):
        if entry == "synthesize":
            v, f = octa()
            kwargs = dict(SMALL)
            if "scale" in overrides:
                kwargs.pop("base_faces")
            return (v, f, sample()), {**kwargs, **overrides}
        if entry == "synthesize_plane":
            return (sample(),), {"levels": 2, "max_size": 16, "size": 16, **overrides}
        if entry == "analysis_pyramid":
            return (sample(32),), {"levels": 2, "max_size": 16, **overrides}
        if entry == "remesh":
            v, f = octa()
            return (v, f), {"target_faces": REMESH_FACES, **overrides}
        if entry == "estimate":
            return (), overrides
        raise AssertionError(entry)
    return Row(id, entry, make, **kw)


# checks for rows that work --------------------------------------------------------------------------------------

def folded_base_has_area(h):
    """A complete hierarchy whose base faces all have area (the remesher keeps no run with a flat face)."""
    assert list(h.face_counts) == [h.face_counts[0], 4 * h.face_counts[0]], h.face_counts
    v, f = np.asarray(h.vertices(0)), np.asarray(h.faces(0))
    area = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    assert (area > 1e-12 * np.abs(v).max() ** 2).all(), area.min()


def remeshed(components=1, boundary_loops=None, near=None):
    def check(r, args, kwargs):
        s = r.stats
        assert len(r.faces) >= 4 and np.isfinite(r.vertices).all()
        assert s["components_out"] == components, s["components_out"]
        if boundary_loops is not None:
            assert s["boundary_loops_out"] == boundary_loops
        if near is not None:  # vertices stay on the input's scale
            assert np.abs(r.vertices).max() <= near * 1.01, np.abs(r.vertices).max()
    return check


def noted(word):
    def check(r, args, kwargs):
        assert any(word in n for n in r.notes), r.notes
    return check


def synthesized(extent=None):
    def check(r, args, kwargs):
        assert len(r.face_colors) == len(r.faces) > 0
        assert np.isfinite(r.face_colors).all() and np.isfinite(r.vertices).all()
        assert (r.face_colors >= 0).all() and (r.face_colors <= 1).all()
        if extent is not None:
            size = np.ptp(r.vertices, axis=0).max()
            assert extent / 2 < size < extent * 2, size
    return check


def pyramid(size, note=None, lo=0.0, hi=1.0):
    def check(p, args, kwargs):
        assert p.size == size, p.size
        for g in p.grids:
            for level in g.gaussian:
                assert np.isfinite(level).all() and level.min() >= lo - 1e-6 and level.max() <= hi + 1e-6
        if note is not None:
            assert any(note in n for n in p.notes), p.notes
    return check


def constant_pyramid(p, args, kwargs):
    for g in p.grids:
        for k in range(1, p.levels):
            assert np.abs(g.laplacian[k]).max() < 1e-5
        assert np.allclose(g.gaussian[-1], 0.25, atol=1e-6)


def constant_synthesis(r, args, kwargs):
    assert np.allclose(r.face_colors, 0.25, atol=1e-6)


def hierarchy_levels(count):
    def check(h, args, kwargs):
        assert h.levels == count and h.check() == []
    return check


def same_as_contiguous(r, args, kwargs):
    v, f = octa()
    ref = surfsynth.remesh(v, f, REMESH_FACES)
    assert np.array_equal(r.faces, ref.faces) and np.array_equal(r.vertices, ref.vertices)


def estimate_ok(e, args, kwargs):
    assert e["finest_faces"] == 100 * 16 and e["memory_mb"] > 0 and e["seconds"] >= 0


ROWS = [
    # --- meshes ---------------------------------------------------------------------------------------------
    mesh_row("mesh-empty", lambda: (np.zeros((0, 3)), np.zeros((0, 3), int)), raises=ValueError,
             fragment="empty mesh", what="0 vertices, 0 faces"),
    mesh_row("mesh-empty-synthesize", lambda: (np.zeros((0, 3)), np.zeros((0, 3), int)), entry="synthesize",
             raises=ValueError, fragment="empty mesh", what="0 vertices, 0 faces (the same check as remesh)"),
    mesh_row("mesh-vertices-no-faces", lambda: (octa()[0], np.zeros((0, 3), int)), raises=ValueError,
             fragment="empty mesh", what="18 vertices, 0 faces"),
    mesh_row("mesh-one-triangle", one_triangle, check=remeshed(1, boundary_loops=1),
             what="a single triangle: remeshed as a disk"),
    mesh_row("mesh-one-triangle-synthesize", one_triangle, entry="synthesize", check=synthesized(extent=1.0),
             what="a single triangle, synthesized"),
    mesh_row("mesh-nan", with_vertices(lambda v: (v.__setitem__((3, 1), np.nan), v)[1]), raises=ValueError,
             fragment="vertex 3 .*NaN", what="a NaN coordinate"),
    mesh_row("mesh-inf-synthesize", with_vertices(lambda v: (v.__setitem__((0, 0), np.inf), v)[1]),
             entry="synthesize", raises=ValueError, fragment="NaN or infinite", what="an infinite coordinate"),
    mesh_row("mesh-index-too-large", with_faces(lambda f, v: (f.__setitem__((4, 2), len(v)), f)[1]),
             raises=ValueError, fragment=r"face 4 refers to vertex 18, outside 0\.\.17", what="index == V"),
    mesh_row("mesh-index-negative", with_faces(lambda f, v: (f.__setitem__((2, 0), -1), f)[1]),
             raises=ValueError, fragment=r"face 2 refers to vertex -1", what="index -1"),
    mesh_row("mesh-index-negative-synthesize", with_faces(lambda f, v: (f.__setitem__((2, 0), -1), f)[1]),
             entry="synthesize", raises=ValueError, fragment=r"face 2 refers to vertex -1, outside 0\.\.17",
             what="index -1 (the same check as remesh)"),
    mesh_row("mesh-index-beyond-int32", with_faces(lambda f, v: (f.__setitem__((1, 1), 2**40 + 1), f)[1]),
             raises=ValueError, fragment="int32 range", what="index 2^40 + 1 (would wrap to 1)"),
    mesh_row("mesh-index-uint64-max", with_faces(lambda f, v: f.astype(np.uint64) + np.uint64(2**63)),
             raises=ValueError, fragment="int64 range", what="uint64 indices >= 2^63"),
    # Messy meshes: repaired and noted by default (repair=True), refused by the strict check.
    mesh_row("mesh-repeated-index", with_faces(lambda f, v: (f.__setitem__(5, [0, 0, 1]), f)[1]),
             check=lambda r, a, k: (remeshed(1)(r, a, k), noted("same vertex")(r, a, k)),
             what="face (0, 0, 1): dropped and noted"),
    mesh_row("mesh-repeated-index-strict", with_faces(lambda f, v: (f.__setitem__(5, [0, 0, 1]), f)[1]),
             options=dict(repair=False), raises=ValueError, fragment="face 5 repeats a vertex",
             what="face (0, 0, 1), repair=False"),
    mesh_row("mesh-zero-area", zero_area, check=lambda r, a, k: (remeshed(1)(r, a, k), noted("no area")(r, a, k)),
             what="three collinear corners: dropped and noted"),
    mesh_row("mesh-zero-area-strict", zero_area, options=dict(repair=False), raises=ValueError,
             fragment="face 32 has zero area", what="three collinear corners, repair=False"),
    mesh_row("mesh-duplicate-face", with_faces(lambda f, v: np.vstack([f, f[7:8]])),
             check=lambda r, a, k: (remeshed(1, 0)(r, a, k), noted("duplicates")(r, a, k)),
             what="face 7 twice: dropped and noted"),
    mesh_row("mesh-duplicate-face-strict", with_faces(lambda f, v: np.vstack([f, f[7:8]])), options=dict(repair=False),
             raises=ValueError, fragment="face 32 uses the same three vertices as face 7", what="face 7 twice"),
    mesh_row("mesh-duplicate-face-reversed-strict", with_faces(lambda f, v: np.vstack([f, f[7:8, ::-1]])),
             options=dict(repair=False), raises=ValueError, fragment="duplicate face",
             what="face 7 again, wound the other way, repair=False"),
    mesh_row("mesh-nonmanifold-edge", fin, check=lambda r, a, k: (remeshed(2)(r, a, k), noted("non-manifold")(r, a, k)),
             what="three faces on one edge: split into a two-face sheet and a triangle"),
    mesh_row("mesh-nonmanifold-edge-strict", fin, options=dict(repair=False), raises=ValueError,
             fragment="non-manifold edge", what="three faces on one edge, repair=False"),
    mesh_row("mesh-nonmanifold-vertex", bowtie, check=lambda r, a, k: (remeshed(2)(r, a, k), noted("bow-ties")(r, a, k)),
             what="two triangles touching at one vertex: split"),
    mesh_row("mesh-nonmanifold-vertex-strict", bowtie, options=dict(repair=False), raises=ValueError,
             fragment="non-manifold vertex", what="two triangles touching at one vertex, repair=False"),
    mesh_row("mesh-nonorientable", moebius, raises=ValueError, fragment="non-orientable", what="a Möbius strip"),
    mesh_row("mesh-flipped-faces", flipped, check=lambda r, a, k: (remeshed(1, 0)(r, a, k), noted("flipped")(r, a, k)),
             what="every other face wound the other way: repaired and noted"),
    mesh_row("mesh-flipped-faces-synthesize", flipped, entry="synthesize", check=synthesized(extent=2.0),
             what="every other face wound the other way, synthesized"),
    mesh_row("mesh-unreferenced-vertices", unreferenced, check=lambda r, a, k: (remeshed(1, 0, near=1.0)(r, a, k),
             noted("unreferenced")(r, a, k)), what="a stray point and an unused NaN vertex: ignored and noted"),
    mesh_row("mesh-scale-1e-6", with_vertices(lambda v: v * 1e-6), entry="synthesize", check=synthesized(2e-6),
             what="a sphere of radius 1e-6"),
    mesh_row("mesh-scale-1e6", with_vertices(lambda v: v * 1e6), entry="synthesize", check=synthesized(2e6),
             what="a sphere of radius 1e6"),
    mesh_row("mesh-far-from-origin", with_vertices(lambda v: v + 1e6), check=remeshed(1, 0),
             what="a unit sphere at (1e6, 1e6, 1e6)"),
    mesh_row("mesh-components-1000x-apart", two_sizes, check=remeshed(2, 0),
             what="spheres of radius 1 and 0.001: both kept"),
    mesh_row("mesh-components-1000x-apart-synthesize", two_sizes, entry="synthesize", check=synthesized(4.0),
             what="spheres of radius 1 and 0.001, synthesized"),
    mesh_row("mesh-faces-float", with_faces(lambda f, v: f.astype(float)), raises=ValueError,
             fragment="faces must be an integer", what="float face indices"),
    mesh_row("mesh-quads", lambda: (octa()[0], np.array([[0, 1, 2, 3]])), raises=ValueError,
             fragment="array of triangles", what="(F, 4) faces"),
    mesh_row("mesh-vertices-2d", lambda: (octa()[0][:, :2], octa()[1]), raises=ValueError, fragment=r"\(V, 3\)",
             what="(V, 2) vertices"),
    mesh_row("mesh-vertices-strings", lambda: (np.array([["a", "b", "c"]] * 3), np.array([[0, 1, 2]])),
             raises=ValueError, fragment="numeric", what="string coordinates"),
    mesh_row("mesh-ragged", lambda: ([[0, 0, 0], [1, 0]], [[0, 1, 2]]), raises=ValueError, fragment="array-like|shape",
             what="a ragged vertex list"),
    mesh_row("mesh-python-lists", lambda: tuple(a.tolist() for a in octa()), check=remeshed(1, 0),
             what="nested Python lists"),
    mesh_row("mesh-strided-float32", lambda: (np.asfortranarray(octa()[0].astype(np.float32)),
                                              np.repeat(octa()[1], 2, axis=0)[::2]),
             check=lambda r, a, k: remeshed(1, 0)(r, a, k), what="Fortran-order float32 vertices, strided faces"),
    Row("mesh-folded-grid-hierarchy", "surface_hierarchy",
        lambda tmp: ((np.array([[-1, -1, 0], [0, -1, 0], [1, -1, 0], [-1, 0, 0], [0, 0, 0], [1, 0, 0], [-1, 1, 0],
                                [-4, -4, 0], [-1, 1, 0]], float),
                      np.array([[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [3, 4, 7], [3, 7, 6], [4, 5, 8], [4, 8, 7]])),
                     dict(levels=2, base_faces=32, seed=256)),
        check=lambda h, a, k: folded_base_has_area(h), isolated=True,
        what="a flat grid folded over itself (found by fuzz_mesh: a run brought vertices together; runs with a "
             "face of no area are not kept, so another seeded run is)"),
    mesh_row("mesh-surface-hierarchy-nan", with_vertices(lambda v: (v.__setitem__((0, 2), np.nan), v)[1]),
             entry="surface_hierarchy", raises=ValueError, fragment="NaN", what="NaN through surface_hierarchy"),

    # --- images ---------------------------------------------------------------------------------------------
    image_row("image-empty", lambda: np.zeros((0, 0, 3), np.float32), raises=ValueError, fragment="empty",
              what="0 x 0 pixels"),
    image_row("image-1x1", lambda: np.full((1, 1, 3), 0.5, np.float32), raises=ValueError,
              fragment="too small for levels=2", what="1 x 1 pixel"),
    image_row("image-1x1-synthesize", lambda: np.full((1, 1, 3), 0.5, np.float32), entry="synthesize_plane",
              raises=ValueError, fragment="too small", what="1 x 1 pixel, synthesize_plane"),
    image_row("image-2d-grey", lambda: sample()[:, :, 0], check=pyramid(16, note="grey"), what="H x W grey"),
    image_row("image-5-channels", lambda: np.zeros((16, 16, 5), np.float32), raises=ValueError,
              fragment="1 to 4 channels", what="5 channels"),
    image_row("image-4d", lambda: np.zeros((2, 16, 16, 3), np.float32), raises=ValueError,
              fragment="H x W or H x W x C", what="a 4-D array"),
    image_row("image-uint16", sixteen_bit, check=pyramid(16), what="uint16 RGB: scaled by 1/65535"),
    image_row("image-png16-file", png16, check=pyramid(16, note="grey"), what="a 16-bit grey PNG file"),
    image_row("image-float-nan", lambda: (lambda a: (a.__setitem__((3, 5, 1), np.nan), a)[1])(sample()),
              raises=ValueError, fragment="non-finite .* row 3, column 5", what="float with one NaN"),
    image_row("image-float-inf", lambda: (lambda a: (a.__setitem__((0, 0, 0), -np.inf), a)[1])(sample()),
              raises=ValueError, fragment="non-finite", what="float with -inf"),
    image_row("image-constant", lambda: np.full((16, 16, 3), 0.25, np.float32), check=constant_pyramid,
              what="one colour: zero Laplacians"),
    image_row("image-constant-synthesize", lambda: np.full((16, 16, 3), 0.25, np.float32), entry="synthesize_plane",
              check=constant_synthesis, what="one colour, synthesized: that colour everywhere"),
    image_row("image-very-wide", lambda: sample(16)[:4].repeat(50, axis=1), raises=ValueError,
              fragment="800 x 4 pixels is too small", what="800 x 4 pixels"),
    image_row("image-very-wide-ok", lambda: np.random.default_rng(2).random((16, 1600, 3)).astype(np.float32),
              check=pyramid(16, note="centre-cropped from 1600 x 16"), what="1600 x 16 pixels: centre-cropped"),
    image_row("image-hdr-values", lambda: sample() * 4 - 1, check=pyramid(16, "outside [0, 1]", lo=-1, hi=3),
              what="floats in [-1, 3]: kept and noted"),
    image_row("image-int32", lambda: np.zeros((16, 16, 3), np.int32), raises=TypeError, fragment="ambiguous",
              what="int32 pixels"),
    image_row("image-bool", lambda: np.zeros((16, 16), bool), raises=TypeError, fragment="dtype bool",
              what="a bool mask"),
    image_row("image-object", lambda: np.array([[None]]), raises=TypeError, fragment="hold numbers",
              what="an object array"),
    image_row("image-missing-file", lambda tmp: os.path.join(tmp, "no-such.png"), raises=ValueError,
              fragment="cannot read", what="a path that does not exist"),
    image_row("image-not-an-image-file", lambda tmp: (open(os.path.join(tmp, "x.png"), "w").write("hello"),
                                                      os.path.join(tmp, "x.png"))[1],
              raises=ValueError, fragment="cannot read", what="a text file named .png"),

    # --- parameters -----------------------------------------------------------------------------------------
    param_row("levels-0", "synthesize", {"levels": 0}, raises=ValueError, fragment="levels must be between 1 and 10"),
    param_row("levels-1", "synthesize_plane", {"levels": 1}, check=synthesized(), what="one level (no pyramid)"),
    param_row("levels-1-mesh", "synthesize", {"levels": 1}, check=synthesized(2.0), what="one level on a mesh"),
    param_row("levels-12", "synthesize", {"levels": 12}, raises=ValueError, fragment="levels must be between 1 and 10, got 12"),
    param_row("levels-12-analysis", "analysis_pyramid", {"levels": 12}, raises=ValueError, fragment="got 12"),
    param_row("levels-float", "synthesize", {"levels": 2.0}, raises=TypeError, fragment="levels must be an integer"),
    param_row("levels-bool", "synthesize", {"levels": True}, raises=TypeError, fragment="levels must be an integer"),
    param_row("levels-string", "analysis_pyramid", {"levels": "3"}, raises=TypeError, fragment="levels must be an integer"),
    param_row("scale-0", "synthesize", {"scale": 0}, raises=ValueError, fragment="scale must be a positive number"),
    param_row("scale-negative", "synthesize", {"scale": -2.5}, raises=ValueError, fragment="scale must be a positive"),
    param_row("scale-nan", "synthesize", {"scale": float("nan")}, raises=ValueError, fragment="scale must be a positive"),
    param_row("scale-inf", "synthesize", {"scale": float("inf")}, raises=ValueError, fragment="scale must be a positive"),
    param_row("scale-billions", "synthesize", {"scale": 1e4}, raises=ValueError,
              fragment="finest faces .* the limit is 16,777,216", what="scale 1e4: ~10^10 faces"),
    param_row("scale-too-small", "synthesize", {"scale": 1e-3}, raises=ValueError,
              fragment=r"scale 0\.001 is too small .* below the 8 the method needs; use scale >= [0-9.]+",
              what="scale 1e-3: under one base face (was clamped to 8 faces silently)"),
    param_row("sample-width-too-large", "synthesize", {"sample_width": 1e6, "scale": None}, raises=ValueError,
              fragment=r"sample_width 1e\+06 makes the sample larger .* use sample_width <= [0-9.]+",
              what="a sample a million units wide on a unit octahedron"),
    param_row("scale-string", "synthesize", {"scale": "2"}, raises=TypeError, fragment="scale must be a number"),
    param_row("scale-and-base-faces", "synthesize", {"scale": 2.0, "base_faces": 32}, raises=ValueError,
              fragment="either base_faces or scale"),
    param_row("base-faces-billions", "synthesize", {"base_faces": 10**9}, raises=ValueError, fragment="the limit is"),
    param_row("hierarchy-base-faces-billions", "remesh", {"target_faces": 10**12}, raises=ValueError,
              fragment="target_faces must be between 4 and"),
    param_row("sampling-unknown", "synthesize", {"sampling": "fancy"}, raises=ValueError,
              fragment="sampling must be one of 'penalized', 'greedy', got 'fancy'"),
    param_row("sampling-none", "synthesize_plane", {"sampling": None}, raises=ValueError, fragment="sampling must be one of"),
    param_row("upsample-unknown", "synthesize_plane", {"upsample": "Paper"}, raises=ValueError, fragment="upsample must be"),
    param_row("analysis-upsample-unknown", "analysis_pyramid", {"upsample": "bicubic"}, raises=ValueError,
              fragment="upsample must be"),
    param_row("search-unknown", "synthesize", {"search": "slow"}, raises=ValueError, fragment="search must be"),
    param_row("two-colourable-unknown", "remesh", {"two_colourable": "on"}, raises=ValueError,
              fragment="two_colourable must be one of 'auto', 'off'"),
    param_row("seed-negative", "synthesize", {"seed": -1}, raises=ValueError, fragment="seed must be"),
    param_row("seed-float", "synthesize_plane", {"seed": 1.5}, raises=TypeError, fragment="seed must be an integer"),
    param_row("seed-huge", "remesh", {"seed": 2**64}, raises=ValueError, fragment="seed must be"),
    param_row("threads-0", "synthesize", {"threads": 0}, raises=ValueError, fragment="threads must be"),
    param_row("max-size-negative", "synthesize", {"max_size": -1}, raises=ValueError, fragment="max_size must be"),
    param_row("max-size-too-small", "analysis_pyramid", {"levels": 3, "max_size": 8}, raises=ValueError,
              fragment="max_size 8 is below the smallest sample 24 px", what="a 32 px sample, max_size 8, levels 3"),
    Row("max-size-too-small-synthesize", "synthesize",
        lambda tmp: ((*octa(), sample(32)), dict(levels=3, base_faces=32, max_size=8)), raises=ValueError,
        fragment="max_size 8 is below the smallest sample 24 px", what="a 32 px sample, max_size 8: names max_size"),
    Row("image-and-max-size-too-small-synthesize", "synthesize",
        lambda tmp: ((*octa(), sample(16)), dict(levels=3, base_faces=32, max_size=8)), raises=ValueError,
        fragment="image of 16 x 16 pixels is too small for levels=3", what="both too small: names the image"),
    param_row("progress-not-callable", "synthesize", {"progress": 5}, raises=TypeError, fragment="progress must be"),
    param_row("penalty-base-below-1", "synthesize_plane", {"penalty_base": 0.5}, raises=ValueError, fragment="penalty_base"),
    param_row("target-faces-0", "remesh", {"target_faces": 0}, raises=ValueError, fragment="target_faces must be"),
    param_row("estimate-ok", "estimate", {"base_faces": 100, "levels": 3, "sample_size": 32}, check=estimate_ok),
    param_row("estimate-levels-0", "estimate", {"base_faces": 100, "levels": 0}, raises=ValueError,
              fragment="levels must be between 1 and 10"),
    param_row("estimate-negative-faces", "estimate", {"base_faces": -5}, raises=ValueError, fragment="base_faces must be"),
    param_row("estimate-string-faces", "estimate", {"base_faces": "many"}, raises=TypeError,
              fragment="base_faces must be an integer"),
    Row("bake-wrong-colour-rows", "bake", lambda tmp: ((*octa(), np.zeros((3, 3), np.float32), *one_triangle(),
                                                      np.zeros((1, 3, 2), np.float32)), {"size": 8}),
        raises=ValueError, fragment="source_colors", isolated=True, what="3 colours for 32 faces"),
    Row("bake-index-out-of-range", "bake", lambda tmp: ((*with_faces(lambda f, v: (f.__setitem__((0, 0), 99), f)[1])(),
                                                        np.zeros((32, 3), np.float32), *one_triangle(),
                                                        np.zeros((1, 3, 2), np.float32)), {"size": 8}),
        raises=ValueError, fragment="99", isolated=True, what="a source face index past the vertices"),
]
ROWS_BY_ID = {row.id: row for row in ROWS}
assert len(ROWS_BY_ID) == len(ROWS), "row ids must be distinct"
CRASH_SELFTEST = "_selftest-segfault"
# SURFSYNTH_MATRIX_ISOLATE=0 runs every row in this process (the sanitizer smoke run in scripts/test.sh:
# a fault there aborts pytest with the sanitizer's report, which fails the run just as well).
ISOLATE = os.environ.get("SURFSYNTH_MATRIX_ISOLATE", "1") != "0"


# --- running one row -------------------------------------------------------------------------------------------

def _snapshot(value):
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, (list, tuple, dict)):
        return copy.deepcopy(value)
    return value


def _unchanged(before, after):
    if isinstance(before, np.ndarray):
        return (isinstance(after, np.ndarray) and before.dtype == after.dtype and before.shape == after.shape
                and np.array_equal(before, after, equal_nan=before.dtype.kind in "fc"))
    if isinstance(before, (list, tuple)):
        return len(before) == len(after) and all(_unchanged(b, a) for b, a in zip(before, after))
    return before == after or before is after


def run_row(row, tmp):
    """Runs one row in this process. Returns {'outcome': 'works' | 'raised', 'type', 'message',
    'check' (the failed check's message, or None), 'modified' (names of changed inputs)}."""
    args, kwargs = row.make(tmp)
    before_args = [_snapshot(a) for a in args]
    before_kwargs = {k: _snapshot(v) for k, v in kwargs.items()}
    out = {"outcome": "works", "type": None, "message": None, "check": None}
    try:
        result = ENTRIES[row.entry](args, kwargs)
    except Exception as exc:  # noqa: BLE001 - the table says which ones are expected
        out.update(outcome="raised", type=type(exc).__name__, message=str(exc))
    else:
        if row.check is not None:
            try:
                row.check(result, args, kwargs)
            except AssertionError as exc:
                out["check"] = f"check failed: {exc!r}"
    out["modified"] = [f"argument {i}" for i, (b, a) in enumerate(zip(before_args, args)) if not _unchanged(b, a)]
    out["modified"] += [k for k, b in before_kwargs.items() if not _unchanged(b, kwargs[k])]
    return out


def run_isolated(row, tmp):
    env = dict(os.environ, PATH="/usr/bin:/bin", SURFSYNTH_MATRIX_TMP=str(tmp))
    env["SURFSYNTH_PYTHONPATH"] = os.path.dirname(os.path.dirname(surfsynth.__file__))
    done = subprocess.run([sys.executable, os.path.abspath(__file__), row.id], capture_output=True, text=True,
                          env=env, timeout=120)
    assert done.returncode == 0, (f"row {row.id} crashed the interpreter (exit {done.returncode}):\n"
                                  f"{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_bad_input(row, tmp_path, request):
    if row.known_bug:
        request.applymarker(pytest.mark.xfail(reason=row.known_bug, strict=True))
    out = run_isolated(row, tmp_path) if row.isolated and ISOLATE else run_row(row, str(tmp_path))
    assert out["modified"] == [], f"{row.id} modified its inputs: {out['modified']}"
    if row.raises is None:
        assert out["outcome"] == "works", f"{row.id}: expected to work, raised {out['type']}: {out['message']}"
        assert out["check"] is None, f"{row.id}: {out['check']}"
    else:
        assert out["outcome"] == "raised", f"{row.id}: expected {row.raises.__name__}, it worked"
        assert out["type"] == row.raises.__name__, f"{row.id}: expected {row.raises.__name__}, got {out['type']}: {out['message']}"
        assert re.search(row.fragment, out["message"]), f"{row.id}: message {out['message']!r} lacks {row.fragment!r}"


def test_the_table_is_big_enough_and_can_fail(tmp_path):
    """At least 30 rows; a row whose expectation is wrong is reported as a failure (the harness is live)."""
    assert len(ROWS) >= 30
    wrong = Row("wrong", "analysis_pyramid", lambda tmp: ((np.zeros((0, 0)),), {}), raises=TypeError, fragment="x")
    out = run_row(wrong, str(tmp_path))
    assert out["outcome"] == "raised" and out["type"] != wrong.raises.__name__


def test_a_crash_in_a_row_fails_that_row_only(tmp_path):
    """The subprocess harness turns a segfault into a failed assertion, not a dead pytest."""
    crash = Row(CRASH_SELFTEST, "estimate", lambda tmp: ((), {}))
    with pytest.raises(AssertionError, match="crashed the interpreter"):
        run_isolated(crash, tmp_path)


def summary():
    counts = {}
    for row in ROWS:
        key = "works" if row.raises is None else row.raises.__name__
        counts[key] = counts.get(key, 0) + 1
    return counts


if __name__ == "__main__":
    if sys.argv[1:] == ["--summary"]:
        print(len(ROWS), summary())
        for row in ROWS:
            print(f"{row.id:40s} {row.entry:18s} {'works' if row.raises is None else row.raises.__name__:10s} "
                  f"{row.what or row.fragment}")
        sys.exit(0)
    if sys.argv[1] == CRASH_SELFTEST:
        import ctypes
        ctypes.string_at(0)  # SIGSEGV
    result = run_row(ROWS_BY_ID[sys.argv[1]], os.environ.get("SURFSYNTH_MATRIX_TMP", "/tmp"))
    print(json.dumps(result))


def test_same_seed_same_colours_for_any_thread_count_and_run():
    """Determinism on a mesh (remesh, butterfly, fast search): threads 1 and 2 and a repeated run give
    identical face colours. Also part of the sanitizer smoke run (scripts/test.sh)."""
    v, f = sphere(2)
    image = sample(24, seed=7)
    runs = [surfsynth.synthesize(v, f, image, levels=3, base_faces=48, max_size=24, seed=11, threads=t)
            for t in (1, 2, 2, None)]
    for other in runs[1:]:
        assert np.array_equal(runs[0].vertices, other.vertices)
        assert np.array_equal(runs[0].face_colors, other.face_colors)
        assert np.array_equal(runs[0].source, other.source)
    assert len(runs[0].face_colors) == runs[0].stats["finest_faces"] > 500
    different = surfsynth.synthesize(v, f, image, levels=3, base_faces=48, max_size=24, seed=12, threads=2)
    assert not np.array_equal(runs[0].face_colors, different.face_colors)
