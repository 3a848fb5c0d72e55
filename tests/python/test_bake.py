"""Native baking onto a UV map (docs/design.md "Baking"), checked without Blender."""
import numpy as np
import pytest

import surfsynth
from surfsynth import _core


@pytest.fixture(scope="module")
def plane():
    h = surfsynth.HierarchyView(_core.lattice_hierarchy(16, 1))
    colours = np.random.default_rng(2).uniform(0.1, 1.0, (h.face_counts[0], 3)).astype(np.float32)
    return h.vertices(0), h.faces(0), colours


def containing_faces(vertices, faces, p):
    a, b, c = (vertices[faces[:, i], :2] for i in range(3))
    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    eps = 1e-9
    s0 = cross(b - a, p - a)
    s1 = cross(c - b, p - b)
    s2 = cross(a - c, p - c)
    return np.nonzero((s0 >= -eps) & (s1 >= -eps) & (s2 >= -eps))[0]


def test_baked_texels_take_the_colour_of_the_surface_under_them(plane):
    v, f, c = plane
    # A square well inside the lattice (whose left and right borders are saw-toothed).
    target_v = np.array([[3, 3, 0], [13, 3, 0], [13, 13, 0], [3, 13, 0]], float)
    target_f = np.array([[0, 1, 2], [0, 2, 3]])
    uvs = ((target_v[:, :2] - 3) / 10)[target_f]
    size = 48
    b = surfsynth.bake(v, f, c, target_v, target_f, uvs, size=size, margin=0)
    assert b.image.shape == (size, size, 3) and b.filled.all()
    rng = np.random.default_rng(0)
    for y, x in rng.integers(0, size, (300, 2)):
        point = 3 + 10 * np.array([(x + 0.5) / size, 1 - (y + 0.5) / size])  # row 0 is the top
        owners = containing_faces(v, f, point)
        assert len(owners) >= 1
        assert any(np.array_equal(b.image[y, x], c[o]) for o in owners), (x, y)


def test_margin_fills_around_islands_and_nothing_further(plane):
    v, f, c = plane
    target_v = np.array([[4, 4, 0], [12, 4, 0], [12, 12, 0], [4, 12, 0]], float)
    target_f = np.array([[0, 1, 2], [0, 2, 3]])
    uvs = np.array([[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]], np.float32)[target_f]
    b = surfsynth.bake(v, f, c, target_v, target_f, uvs, size=64, margin=3)
    inside = b.filled
    ys, xs = np.nonzero(inside)
    assert ys.min() == 16 and ys.max() == 47 and xs.min() == 16 and xs.max() == 47
    painted = b.image.sum(axis=2) > 0
    assert painted[13:51, 13:51].all(), "three rings of margin around the island"
    assert not painted[:12].any() and not painted[52:].any()
    assert b.stats["texels_margin"] == 38 * 38 - 32 * 32


def test_same_bake_for_any_thread_count(plane):
    v, f, c = plane
    tv = np.array([[0, 0, 0], [16, 0, 0], [0, 16, 0]], float)
    tf = np.array([[0, 1, 2]])
    uvs = np.array([[[0.1, 0.1], [0.9, 0.2], [0.3, 0.8]]], np.float32)
    a = surfsynth.bake(v, f, c, tv, tf, uvs, size=40, margin=4, threads=1)
    b = surfsynth.bake(v, f, c, tv, tf, uvs, size=40, margin=4, threads=2)
    assert np.array_equal(a.image, b.image) and np.array_equal(a.filled, b.filled)


@pytest.mark.parametrize("change, exc, fragment", [
    ({"size": 0}, ValueError, "size"),
    ({"margin": -1}, ValueError, "margin"),
    ({"target_uvs": np.zeros((2, 3))}, ValueError, "target_uvs"),
    ({"source_colors": np.zeros((3, 3), np.float32)}, ValueError, "source_colors"),
    ({"target_faces": np.array([[0, 1, 9]])}, ValueError, "target mesh"),
    ({"target_uvs": np.full((1, 3, 2), np.nan, np.float32)}, ValueError, "not finite"),
])
def test_bad_bake_input(plane, change, exc, fragment):
    v, f, c = plane
    args = dict(source_vertices=v, source_faces=f, source_colors=c,
                target_vertices=np.eye(3), target_faces=np.array([[0, 1, 2]]),
                target_uvs=np.array([[[0, 0], [1, 0], [0, 1]]], np.float32), size=8, margin=1)
    args.update(change)
    with pytest.raises(exc, match=fragment):
        surfsynth.bake(**args)
