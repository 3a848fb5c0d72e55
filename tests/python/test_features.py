"""Hard surfaces: feature lines found, kept by remeshing and subdivision, and the texture across them."""
from __future__ import annotations


import numpy as np
import pytest

import surfsynth
from surfsynth import remesh, surface_hierarchy

import surface_fixtures as fixtures  # noqa: E402
from crease_measures import dihedral_edges, measure  # noqa: E402
from meshio_lite import read_mesh  # noqa: E402

from conftest import mesh_cases  # noqa: E402

# Smooth meshes: holes and unreferenced vertices, closed genus 0, closed genus 1, an open surface; the shared
# scans they stand in for (the Stanford bunny, camelhead) when the shared data is here.
SMOOTH_MESHES = mesh_cases("holey_sphere.obj", "spot.obj", "bob.obj", "bumpy_disk.off",
                           shared=["stanford-bunny.obj", "camelhead.off"])
CREASE_MESHES = fixtures.CREASE


def test_remesh_reports_feature_lines_and_keeps_the_interface():
    v, f = fixtures.box(n=6)
    r = remesh(v, f, 800, seed=0, two_colourable="auto", features="auto", feature_angle=None, feature_edges=None,
               repair=True)
    s = r.stats
    assert s["feature_edges_in"] == 72 and s["corners_in"] == 8 and s["corners_out"] == 8
    assert s["feature_edges_out"] == len(r.feature_edges) > 12
    assert r.feature_edges.shape[1] == 2 and r.feature_edges.dtype == np.int32
    assert sorted(map(tuple, np.abs(r.vertices[r.corners]))) == [(1.0, 1.0, 1.0)] * 8
    off = remesh(v, f, 800, seed=0, features="off")
    assert off.stats["feature_edges_in"] == 0 and len(off.feature_edges) == 0
    # A lower angle finds the same 90 degree edges; one above 90 finds none.
    assert remesh(v, f, 800, feature_angle=20).stats["feature_edges_in"] == 72
    assert remesh(v, f, 800, feature_angle=100).stats["feature_edges_in"] == 0


@pytest.mark.parametrize("name", sorted(CREASE_MESHES))
@pytest.mark.parametrize("base_faces", [2000, 8000])
def test_crease_meshes_keep_their_edges_sharp(name, base_faces):
    """Every input feature edge has a feature line in the output, corners are kept, and the finest
    level's crease stand-off is at most 1.5 times the smooth parts' and at most 0.3% at 8,000 faces;
    topology, face count, the 2-colouring and the shape floors as for smooth meshes; the smallest
    angle beside the lines at least 20 degrees (seed 0)."""
    if base_faces == 8000 and name in ("capped_cylinder", "notched_box"):
        pytest.skip("the two slowest at 8,000 faces run in scripts/measure/feature_report.py")  # CI time
    v, f = CREASE_MESHES[name]()
    row = measure(surfsynth, name, v, f, base_faces, 3, "auto")
    assert row["topology_kept"] and row["two_colourable"]
    assert abs(row["face_count"] / base_faces - 1) <= 0.10
    assert row["feature_edges_in"] == row["input_sharp_edges"] > 0
    assert row["corners_out"] == row["corners_in"]
    crease, smooth = row["crease_standoff"], row["smooth_standoff"]
    assert crease["mean"] <= max(1.5 * smooth["mean"], 1e-6)
    if base_faces == 8000:
        assert crease["mean"] <= 0.003
    # The shape floors of a 2-colourable base, away from the lines (the feature faces reported apart).
    assert row["smooth_min_angle_deg"] >= 20 and row["smooth_angle_p1_deg"] >= 32
    assert row["smooth_area_cv"] <= 0.25 and row["valence6_fraction"] >= 0.7
    # Beside the lines too: no face of three consecutive vertices of a curved line (the capped
    # cylinder's rims gave 4.6 degrees at 2,000 faces before even_out_line_slivers).
    assert row["feature_min_angle_deg"] >= 20, row["feature_min_angle_deg"]
    # Without features the same edges are rounded off.
    if base_faces == 2000:
        plain = measure(surfsynth, name, v, f, base_faces, 3, "off")
        assert plain["crease_standoff"]["mean"] > 10 * max(crease["mean"], 1e-5)


def test_input_feature_edges_have_output_lines():
    v, f = fixtures.notched_box()
    r = remesh(v, f, 2000)
    edges = dihedral_edges(v, f)
    t = np.linspace(0, 1, 7)[:, None, None]
    points = (v[edges[:, 0]][None] * (1 - t) + v[edges[:, 1]][None] * t).reshape(-1, 3)
    d, _ = surfsynth._core.closest_points(r.vertices, r.feature_edges.astype(np.int64), points)
    assert d.max() < 1e-9


def test_user_feature_edges_are_kept_on_a_smooth_sphere():
    """A line the user marks (here the equator of a sphere) is kept exactly where it is, though nothing
    is sharp there; mode "edges" takes only the given lines."""
    v, f = fixtures.uv_sphere(columns=48, rows=24)[:2]
    equator = np.flatnonzero(np.abs(v[:, 2]) < 1e-9)
    ring = equator[np.argsort(np.arctan2(v[equator, 1], v[equator, 0]))]
    marked = np.stack([ring, np.roll(ring, -1)], 1)
    assert remesh(v, f, 1000).stats["feature_edges_in"] == 0
    r = remesh(v, f, 1000, features="edges", feature_edges=marked)
    assert r.stats["feature_edges_in"] == len(marked)
    line = np.unique(r.feature_edges)
    assert len(line) >= 20 and np.abs(r.vertices[line, 2]).max() < 1e-12
    d, _ = surfsynth._core.closest_points(v, marked.astype(np.int64), r.vertices[line])
    assert d.max() < 1e-12  # on the marked polygon itself
    assert r.stats["two_colourable"]


@pytest.mark.parametrize("edges, message", [
    ([[0, 10**6]], "outside"),
    ([[0, 1, 2]], "(E, 2)"),
    ([[0.5, 1.0]], "integer"),
])
def test_bad_feature_edges_are_refused(edges, message):
    v, f = fixtures.box(n=2)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        remesh(v, f, 100, feature_edges=edges)


def test_feature_edge_that_is_no_edge_is_refused():
    v, f = fixtures.box(n=2)
    far = int(np.argmax(np.linalg.norm(v - v[f[0, 0]], axis=1)))
    with pytest.raises(ValueError, match="is not an edge of any face"):
        remesh(v, f, 100, feature_edges=[[int(f[0, 0]), far]])


@pytest.mark.parametrize("kwargs, message", [
    ({"features": "sharp"}, "features"),
    ({"feature_angle": 0}, "feature_angle"),
    ({"feature_angle": "40"}, "feature_angle"),
])
def test_bad_feature_options_are_refused(kwargs, message):
    v, f = fixtures.box(n=2)
    with pytest.raises((ValueError, TypeError), match=message):
        remesh(v, f, 100, **kwargs)


def test_user_feature_edges_follow_welded_and_split_vertices():
    """The repair renumbers vertices: a sharp mark on the caller's numbering still finds its edge
    when the mesh comes in pieces (a cube whose sides are separate, welded by the repair)."""
    v, f = fixtures.box(n=4)
    split_v = v[f.reshape(-1)]  # every face its own three vertices
    split_f = np.arange(len(split_v)).reshape(-1, 3)
    r = remesh(split_v, split_f, 600, features="edges", feature_edges=split_f[:1, :2])
    assert r.stats["repairs"]["welded_vertices"] > 0
    assert r.stats["feature_edges_in"] == 1 and r.stats["corners_in"] == 2


def test_hierarchy_levels_carry_the_creases():
    v, f = fixtures.capped_cylinder(n=48, rows=8, rings=4)
    h = surface_hierarchy(v, f, levels=3, base_faces=600)
    counts = [len(h.crease_edges(k)) for k in range(3)]
    assert counts[0] > 0 and counts[1] == 2 * counts[0] and counts[2] == 4 * counts[0]
    for k in range(3):  # the rims stay circles of radius 1 at z = +-1
        p = h.vertices(k)[np.unique(h.crease_edges(k))]
        assert np.abs(np.abs(p[:, 2]) - 1).max() < 1e-12
        assert np.abs(np.hypot(p[:, 0], p[:, 1]) - 1).max() < 0.01
    assert h.corner_vertices(0) is not None and h.corner_vertices(0).sum() == 0  # circles have no corners


def test_texture_flows_across_a_crease():
    """A crease changes the surface, not the texture: neighbourhoods reach across it as over a smooth
    fold, and synthesis on a box runs as on any mesh."""
    v, f = fixtures.box(n=4)
    h = surface_hierarchy(v, f, levels=2, base_faces=400)
    faces = h.faces(1)
    crease = {tuple(e) for e in h.crease_edges(1)}
    # Faces on either side of a crease edge.
    sides = {}
    for i, t in enumerate(faces):
        for k in range(3):
            a, b = int(t[k]), int(t[(k + 1) % 3])
            if (min(a, b), max(a, b)) in crease:
                sides.setdefault((min(a, b), max(a, b)), []).append(i)
    pairs = [p for p in sides.values() if len(p) == 2]
    assert len(pairs) > 50
    stencils = h.neighbourhoods(1)
    across = sum(1 for a, b in pairs if b in set(stencils[a]) and a in set(stencils[b]))
    assert across == len(pairs)
    sample = (np.random.default_rng(0).random((32, 32, 3)) * 255).astype(np.uint8)
    r = surfsynth.synthesize(v, f, sample, levels=2, base_faces=400, seed=1, max_size=32)
    # The result's sharp edges are edges of its faces and lie on the box's twelve edges.
    assert len(r.feature_edges) > 50
    face_edges = {tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))) for t in r.faces for k in range(3)}
    assert all(tuple(sorted(map(int, e))) in face_edges for e in r.feature_edges)
    ends = r.vertices[r.feature_edges.reshape(-1)]
    assert ((np.abs(np.abs(ends) - 1) < 1e-9).sum(axis=1) >= 2).all()
    assert r.face_colors.shape == (len(r.faces), 3) and np.isfinite(r.face_colors).all()


@pytest.mark.parametrize("path", SMOOTH_MESHES, ids=lambda p: p.name)
def test_smooth_meshes_have_no_feature_lines_at_2000_faces(path):
    """No false features: the scans' sharp-looking spots (ear rims, folds) are ragged or too short for
    the base, and the procedural meshes' hole rims and boundaries are no creases, so "auto" leaves the
    result exactly as "off" does."""
    v, f = read_mesh(str(path))
    auto = remesh(v, f, 2000)
    assert auto.stats["feature_edges_in"] == 0
    off = remesh(v, f, 2000, features="off")
    assert np.array_equal(auto.vertices, off.vertices) and np.array_equal(auto.faces, off.faces)
