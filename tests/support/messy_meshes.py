"""Messy meshes, one per kind of defect that real models have, each small and procedural: the
repair table of tests/python/test_repair.py and scripts/measure/repair_table.py (surfsynth's repair beside
MeshFix). REPAIRED: (kind, builder, the repair count that must be positive, a word of the note);
REFUSED: (kind, builder, a word of the error)."""
import numpy as np

from surface_fixtures import moebius, sphere


TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def grid(n=4):
    """An open n x n square of quads split in two, counter-clockwise seen from +z."""
    t = np.linspace(0, 1, n + 1)
    x, y = np.meshgrid(t, t)
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    f = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            f += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
    return v, np.array(f)


def tetrahedron(points):
    """Faces of the tetrahedron on four points (indices 0..3), wound outwards."""
    p = np.asarray(points, float)
    centre = p.mean(axis=0)
    faces = []
    for a, b, c in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
        n = np.cross(p[b] - p[a], p[c] - p[a])
        faces.append((a, b, c) if np.dot(n, p[a] - centre) > 0 else (a, c, b))
    return faces


def two_tetrahedra(shared):
    """Two closed tetrahedra sharing their first `shared` vertices (1: a point, 2: an edge)."""
    first = [[0, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 1]]
    second = [[0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, 0, -1]] if shared == 2 else \
        [[0, 0, 0], [-1, 0, 0], [0, -1, 0], [0, 0, -1]]
    v = np.array(first + second[shared:], float)
    index = list(range(shared)) + list(range(4, 4 + 4 - shared))
    f = tetrahedron(first) + [tuple(index[i] for i in face) for face in tetrahedron(second)]
    return v, np.array(f)


def book():
    """Three triangles on one edge (a book of three pages)."""
    v = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 0.5], [-0.5, 0.8, 0.5], [-0.5, -0.8, 0.5]], float)
    return v, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def bow_tie():
    v = np.array([[0, 0, 0], [1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0]], float)
    return v, np.array([[0, 2, 1], [0, 3, 4]])


def split_seam():
    """The grid with its middle column of vertices doubled: the faces left of it use one copy, the
    right the other (as exports split UV seams)."""
    v, f = grid()
    column = np.nonzero(np.isclose(v[:, 0], 0.5))[0]
    copies = np.arange(len(v), len(v) + len(column))
    v = np.concatenate([v, v[column]])
    right = v[f].mean(axis=1)[:, 0] > 0.5
    for c, d in zip(column, copies):
        f[right & np.any(f == c, axis=1)] = np.where(f[right & np.any(f == c, axis=1)] == c, d,
                                                     f[right & np.any(f == c, axis=1)])
    return v, f


def with_face(extra, base=grid):
    v, f = base()
    return v, np.concatenate([f, np.array([extra])])


def coincident():
    v, f = grid()
    v = np.concatenate([v, v[6:7] + 1e-9])  # a second vertex 1e-9 from vertex 6
    f[np.nonzero(np.any(f == 6, axis=1))[0][0]] = np.where(f[np.any(f == 6, axis=1)][0] == 6, len(v) - 1,
                                                           f[np.any(f == 6, axis=1)][0])
    return v, f


def flipped():
    v, f = grid()
    f[5] = f[5][::-1]
    return v, f


def unreferenced():
    v, f = grid()
    return np.concatenate([v, [[5, 5, 5], [6, 6, 6]]]), f


def nan_vertex():
    v, f = grid()
    v[3, 1] = np.nan
    return v, f


def all_slivers():
    return np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float), np.array([[0, 1, 2], [2, 1, 0]])


def folded_flap():
    """A face on grid edge (6, 7) folded onto the grid face (6, 7, 12) beside it (an overlapping flap)."""
    return with_face([6, 7, 13])


def same_way_book():
    """Three faces on one edge that all run it the same way: a grid face wound the wrong way beside
    its neighbour across edge (6, 7), and a fin standing on that edge."""
    v, f = grid()
    v = np.concatenate([v, [[0.3, 0.25, 0.5]]])
    f = f.copy()
    wrong = next(k for k, t in enumerate(f.tolist()) if 7 in t and 6 in t and t.index(7) == (t.index(6) + 2) % 3)
    f[wrong] = f[wrong][::-1]
    return v, np.concatenate([f, [[6, 7, len(v) - 1]]])


REPAIRED = [  # kind, mesh, the count that must be positive, a word of the note
    ("non-manifold edge (three faces)", book, "nonmanifold_edges", "non-manifold edge"),
    ("non-manifold edge (two closed parts)", lambda: two_tetrahedra(2), "nonmanifold_edges", "non-manifold edge"),
    ("non-manifold edge (three faces one way)", same_way_book, "nonmanifold_edges", "non-manifold edge"),
    ("overlapping flap", folded_flap, "overlapping_faces", "overlapping flaps"),
    ("non-manifold vertex (two parts at a point)", lambda: two_tetrahedra(1), "split_vertices", "fans"),
    ("bow-tie", bow_tie, "split_vertices", "bow-ties"),
    ("split seam", split_seam, "welded_vertices", "welded"),
    ("coincident vertices", coincident, "welded_vertices", "welded"),
    ("duplicate face", lambda: with_face([0, 1, 6]), "duplicate_faces", "duplicates"),
    ("duplicate face, reversed", lambda: with_face([6, 1, 0]), "duplicate_faces", "duplicates"),
    ("zero-area sliver", lambda: with_face([0, 1, 2]), "degenerate_faces", "no area"),
    ("repeated index", lambda: with_face([3, 3, 4]), "collapsed_faces", "same vertex"),
    ("flipped face", flipped, None, "flipped"),
    ("unreferenced vertices", unreferenced, None, "unreferenced"),
]

REFUSED = [  # kind, mesh, a word of the error
    ("NaN coordinate", nan_vertex, "NaN"),
    ("index out of range", lambda: with_face([0, 1, 99]), "outside"),
    ("nothing left", all_slivers, "nothing is left"),
    ("non-orientable (Moebius strip)", moebius, "non-orientable"),
]


def messy_spheres(count, seed=0):
    """A sphere with flaps: faces on its edges towards a vertex near the edge's face's apex, either way
    round (most fold onto the sheet, some stand off it and share further edges), and in every third
    case those faces of the sheet wound the wrong way too."""
    v, f = sphere(2)
    rng = np.random.default_rng(seed)
    for trial in range(count):
        messy = f.copy()
        chosen = rng.choice(len(f), size=rng.integers(1, 30), replace=False)
        if trial % 3 == 0:
            messy[chosen] = messy[chosen][:, ::-1]
        flaps = []
        for i in chosen:
            a, b, c = f[i]
            near = np.argsort(np.linalg.norm(v - v[c], axis=1))[1:6]
            apex = rng.choice([x for x in near if x not in (a, b)])
            flaps.append([a, b, apex] if rng.random() < 0.5 else [b, a, apex])
        yield v, np.concatenate([messy, np.array(flaps)])
