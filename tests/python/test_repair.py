"""Messy meshes are repaired, not refused, where the repair is unambiguous: a table of kinds, each
either repaired with a note and a count, or an error that says why it cannot be; the input arrays are
never modified; repair=False keeps the strict check."""

import numpy as np
import pytest

from messy_meshes import REFUSED, REPAIRED, book, messy_spheres, split_seam  # noqa: E402
from surface_fixtures import sphere  # noqa: E402

import surfsynth  # noqa: E402


@pytest.mark.parametrize("kind,make,count,word", REPAIRED, ids=[r[0] for r in REPAIRED])
def test_repaired_with_a_note(kind, make, count, word):
    v, f = make()
    v0, f0 = v.copy(), f.copy()
    r = surfsynth.repair_mesh(v, f)
    np.testing.assert_array_equal(v, v0)  # the caller's arrays are left alone
    np.testing.assert_array_equal(f, f0)
    assert any(word in n for n in r.notes), (kind, r.notes)
    if count is not None:
        assert r.repairs[count] > 0, (kind, r.repairs)
    # The result is what the strict check accepts, on the input's own positions.
    strict = surfsynth.repair_mesh(r.vertices, r.faces, repair=False)
    assert len(strict.faces) == len(r.faces)
    np.testing.assert_array_equal(r.vertices, v[r.input_vertex])
    if count in ("nonmanifold_edges", "split_vertices", "duplicate_faces", "degenerate_faces", "collapsed_faces"):
        with pytest.raises(ValueError):
            surfsynth.repair_mesh(v, f, repair=False)


@pytest.mark.parametrize("kind,make,word", REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_with_the_reason(kind, make, word):
    v, f = make()
    with pytest.raises(ValueError, match=word):
        surfsynth.repair_mesh(v, f)


def test_split_seam_closes_and_book_splits():
    v, f = split_seam()
    r = surfsynth.repair_mesh(v, f)
    assert len(r.vertices) == 25 and r.repairs["welded_vertices"] == 5  # the grid's own vertices again
    v, f = book()
    r = surfsynth.repair_mesh(v, f)
    # Two pages stay joined, the third is cut off with its own copy of the edge.
    assert len(r.faces) == 3 and len(r.vertices) == 7 and r.repairs["split_vertices"] == 2


def test_zip_seams_closes_split_seams_and_only_them():
    """The add-on's seam zipping, in the core: a seam split for UVs closes into the grid again, and the
    caller learns where every vertex went; vertices that only touch, or an edge that three boundary
    edges run along, stay apart; the arrays given are not modified."""
    v, f = split_seam()
    v0, f0 = v.copy(), f.copy()
    zipped, faces, merged, new_index = surfsynth.zip_seams(v, f)
    np.testing.assert_array_equal(v, v0)
    np.testing.assert_array_equal(f, f0)
    assert merged == 5 and len(zipped) == 25 and len(faces) == len(f)
    np.testing.assert_array_equal(zipped[new_index], v)  # every vertex went to one at its own place
    np.testing.assert_array_equal(faces, new_index[f])
    np.testing.assert_array_equal(zipped, v[:25])  # the smallest index of each merged set is kept
    # Closed: every edge now has a twin running the other way.
    directed = {(int(a), int(b)) for t in faces for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    interior = sum((b, a) in directed for a, b in directed)
    assert interior == len(directed) - 16  # only the grid's own rim (4 x 4 edges) stays open
    # Two triangles whose corners touch at one position (two vertices there): no edge pairs, nothing merges.
    touching = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0], [-1, 0, 0], [0, -1, 0]], float)
    _, _, merged, new_index = surfsynth.zip_seams(touching, np.array([[0, 1, 2], [3, 4, 5]]))
    assert merged == 0 and list(new_index) == list(range(6))
    # Three boundary edges along one segment: ambiguous, left alone.
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 0], [0, -1, 0], [0, 0, 0], [1, 0, 0],
                    [0, 0, 1]], float)
    _, _, merged, _ = surfsynth.zip_seams(tri, np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]]))
    assert merged == 0
    with pytest.raises(ValueError, match="outside"):
        surfsynth.zip_seams(v, np.array([[0, 1, 99]]))


def test_flaps_and_wrong_windings_on_shared_edges_are_repaired():
    """Edges of three or more faces in any directions, flaps folded onto the sheet: before the pairing
    by geometry, 96 of 300 such spheres were refused ("the third face on edge"). Now every one is
    repaired into a mesh the strict check takes, or refused as non-orientable (a flap can twist a
    sheet), and nearly all are repaired."""
    repaired = 0
    for v, f in messy_spheres(90):
        try:
            r = surfsynth.repair_mesh(v, f)
        except ValueError as e:
            assert "non-orientable" in str(e), str(e)
            continue
        surfsynth.repair_mesh(r.vertices, r.faces, repair=False)  # what validation accepts
        repaired += 1
    assert repaired >= 86, repaired


def test_a_crowd_on_one_edge_is_split_quickly():
    """Forty pages on one edge, either way round (past 32 the pairing is by direction, in face order,
    not best-first by geometry, whose cost grows as the cube of the pages)."""
    angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    v = np.concatenate([[[0, 0, 0], [0, 0, 1]], np.stack([np.cos(angles), np.sin(angles), 0.5 + 0 * angles], 1)])
    f = np.array([[0, 1, 2 + k] if k % 2 else [1, 0, 2 + k] for k in range(40)])
    r = surfsynth.repair_mesh(v, f)
    assert r.repairs["nonmanifold_edges"] == 1 and len(r.faces) == 40
    surfsynth.repair_mesh(r.vertices, r.faces, repair=False)


def test_messy_sphere_remeshes_and_synthesizes():
    """A sphere with a fin on an edge, a duplicated face and a doubled vertex: remeshed and textured
    (the fin comes off as its own piece); refused with repair=False."""
    v, f = sphere(2)
    a, b = f[0][0], f[0][1]
    tip = (v[a] + v[b]) / 2 * 1.4
    v = np.concatenate([v, [tip]])
    f = np.concatenate([f, [[a, b, len(v) - 1]], [f[7]]])
    r = surfsynth.remesh(v, f, target_faces=200, seed=1)
    assert r.stats["repairs"]["nonmanifold_edges"] == 1 and r.stats["repairs"]["duplicate_faces"] == 1
    assert any("non-manifold" in n for n in r.notes)
    with pytest.raises(ValueError, match="non-manifold|duplicate"):
        surfsynth.remesh(v, f, target_faces=200, repair=False)
    result = surfsynth.synthesize(v, f, np.random.default_rng(0).random((32, 32, 3)), levels=2, base_faces=64,
                                  max_size=16, seed=1)
    assert len(result.faces) > 0
    assert any("non-manifold" in n for n in result.stats["notes"])
