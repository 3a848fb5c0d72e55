"""Procedural test surfaces for the scripts and tests (the first three as tests/cpp/surface_fixtures.hpp;
tori in a row of any genus, by marching tetrahedra):
sphere, torus, open cylinder (two boundary loops); and two with UV maps for bakes: the flat unit square
and a latitude-longitude sphere."""
from __future__ import annotations

import numpy as np


def sphere(n=6):
    """Octahedron refined n times by midpoint splits, projected on the unit sphere (8 * 4**n faces)."""
    v = [np.array(p, float) for p in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]]
    f = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    for _ in range(n):
        mids, out = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in mids:
                p = v[a] + v[b]
                v.append(p / np.linalg.norm(p))
                mids[key] = len(v) - 1
            return mids[key]

        for a, b, c in f:
            x, y, z = mid(a, b), mid(b, c), mid(c, a)
            out += [(x, y, z), (a, x, z), (b, y, x), (c, z, y)]
        f = out
    return np.array(v), np.array(f, np.int64)


def torus(n=120, m=48, big=1.0, small=0.4):
    """Periodic lattice on a torus, n x m vertices."""
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    u, w = 2 * np.pi * i / n, 2 * np.pi * j / m
    v = np.stack([(big + small * np.cos(w)) * np.cos(u), (big + small * np.cos(w)) * np.sin(u), small * np.sin(w)], -1)
    idx = lambda a, b: (a % n) * m + (b % m)
    f = []
    for a in range(n):
        for b in range(m):
            f += [(idx(a, b), idx(a + 1, b), idx(a, b + 1)), (idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1))]
    return v.reshape(-1, 3), np.array(f, np.int64)


def cylinder(n=120, m=60, radius=1.0, height=2.0):
    """Open cylinder, n around and m rows: two boundary loops."""
    v = [(radius * np.cos(2 * np.pi * (i + 0.5 * j) / n), radius * np.sin(2 * np.pi * (i + 0.5 * j) / n),
          height * j / (m - 1)) for j in range(m) for i in range(n)]
    f = []
    for j in range(m - 1):
        for i in range(n):
            a, b, c, d = j * n + i, j * n + (i + 1) % n, (j + 1) * n + i, (j + 1) * n + (i + 1) % n
            f += [(a, b, c), (b, d, c)]
    return np.array(v), np.array(f, np.int64)


def flat_square(quads=16):
    """The unit square in z = 0 as a regular grid of quads split into triangles, counter-clockwise
    seen from +z. Returns vertices (V, 3), faces (F, 3) and per-corner UVs (F, 3, 2) = (x, y)."""
    t = np.linspace(0.0, 1.0, quads + 1)
    x, y = np.meshgrid(t, t, indexing="xy")
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i, j = np.meshgrid(np.arange(quads), np.arange(quads), indexing="xy")
    a = (j * (quads + 1) + i).ravel()  # lower-left corner of each quad
    b, c, d = a + 1, a + quads + 2, a + quads + 1  # lower-right, upper-right, upper-left
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    uvs = vertices[faces][:, :, :2].astype(np.float32)
    return vertices, faces, uvs


def uv_sphere(columns=64, rows=32, radius=1.0):
    """A closed latitude-longitude sphere (one vertex per pole, the seam's vertices shared) with
    per-corner UVs u = longitude / 2 pi, v = (latitude + pi / 2) / pi (the seam's corners at u = 1).
    Returns vertices (V, 3), faces (F, 3) counter-clockwise seen from outside, uvs (F, 3, 2)."""
    lat = np.pi * (np.arange(1, rows) / rows - 0.5)  # the rings between the poles
    lon = 2 * np.pi * np.arange(columns) / columns
    ring = np.stack([np.cos(lat)[:, None] * np.cos(lon)[None, :], np.cos(lat)[:, None] * np.sin(lon)[None, :],
                     np.repeat(np.sin(lat)[:, None], columns, axis=1)], axis=2).reshape(-1, 3)
    south, north = len(ring), len(ring) + 1
    vertices = radius * np.concatenate([ring, [[0, 0, -1], [0, 0, 1]]])
    index = lambda r, c: r * columns + c % columns
    faces, uvs = [], []
    corner_uv = lambda r, c: (c / columns, (r + 1) / rows)  # ring r sits at v = (r + 1) / rows
    for c in range(columns):
        faces.append((south, index(0, c + 1), index(0, c)))
        uvs.append([((c + 0.5) / columns, 0.0), corner_uv(0, c + 1), corner_uv(0, c)])
        faces.append((north, index(rows - 2, c), index(rows - 2, c + 1)))
        uvs.append([((c + 0.5) / columns, 1.0), corner_uv(rows - 2, c), corner_uv(rows - 2, c + 1)])
        for r in range(rows - 2):
            a, b, d, e = index(r, c), index(r, c + 1), index(r + 1, c), index(r + 1, c + 1)
            faces += [(a, b, e), (a, e, d)]
            uvs += [[corner_uv(r, c), corner_uv(r, c + 1), corner_uv(r + 1, c + 1)],
                    [corner_uv(r, c), corner_uv(r + 1, c + 1), corner_uv(r + 1, c)]]
    return vertices, np.array(faces, np.int32), np.array(uvs, np.float32)


def moebius(n=12):
    """A Moebius strip of n quads split in two: orientable nowhere (the remesher's input check refuses it)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = []
    for a in t:
        for s in (-0.3, 0.3):
            v.append([(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a), s * np.sin(a / 2)])
    f = []
    for i in range(n):
        a, b = 2 * i, 2 * i + 1
        c, d = (2 * i + 2, 2 * i + 3) if i + 1 < n else (1, 0)  # the half twist: the sides swap as it closes
        f += [(a, c, b), (b, c, d)]
    return np.array(v), np.array(f)


# Marching tetrahedra: each grid cube split into six tetrahedra around its main diagonal (the split
# agrees across neighbouring cubes, so the surface closes up), corners named by bits x + 2y + 4z.
_CUBE_TETS = ((0, 1, 3, 7), (0, 3, 2, 7), (0, 2, 6, 7), (0, 6, 4, 7), (0, 4, 5, 7), (0, 5, 1, 7))


def implicit_surface(f, lo, hi, h):
    """The zero set of f (vectorised over (..., 3) points; negative inside) on a grid of spacing h over
    the box lo..hi, as a closed, consistently oriented triangle mesh (normals point where f grows)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    n = np.maximum(np.ceil((hi - lo) / h).astype(int), 1) + 1
    axes = [lo[a] + h * np.arange(n[a]) for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    value = f(grid)
    # No grid point on or next to the surface: no crossings that coincide, no faces of no area.
    near = np.abs(value) < 1e-2 * h
    value[near] = np.where(value[near] < 0, -1e-2 * h, 1e-2 * h)
    index = lambda i, j, k: (i * n[1] + j) * n[2] + k
    i, j, k = np.meshgrid(*(np.arange(n[a] - 1) for a in range(3)), indexing="ij")
    corners = np.stack([index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)) for c in range(8)], -1).reshape(-1, 8)
    inside = value[corners] < 0
    straddle = inside.any(1) & ~inside.all(1)
    corners = corners[straddle]
    points, faces, at = [], [], {}

    def crossing(a, b):
        key = (min(a, b), max(a, b))
        if key not in at:
            t = value[a] / (value[a] - value[b])
            points.append(grid[a] + t * (grid[b] - grid[a]))
            at[key] = len(points) - 1
        return at[key]

    for cube in corners:
        for tet in _CUBE_TETS:
            g = [int(cube[c]) for c in tet]
            ins = [x for x in g if value[x] < 0]
            out = [x for x in g if value[x] >= 0]
            if len(ins) in (1, 3):
                lone, rest = (ins[0], out) if len(ins) == 1 else (out[0], ins)
                faces.append([crossing(lone, r) for r in rest])
            elif len(ins) == 2:
                a, b = ins
                c, d = out
                q = [crossing(a, c), crossing(a, d), crossing(b, d), crossing(b, c)]
                faces += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    v = np.array(points)
    f_ = np.array(faces, np.int64)
    # Orient every face along the gradient of f at its centroid.
    centre = v[f_].mean(1)
    eps = 1e-4 * h
    grad = np.stack([(f(centre + eps * e) - f(centre - eps * e)) for e in np.eye(3)], -1)
    normal = np.cross(v[f_[:, 1]] - v[f_[:, 0]], v[f_[:, 2]] - v[f_[:, 0]])
    flip = (normal * grad).sum(1) < 0
    f_[flip] = f_[flip][:, ::-1]
    return v, f_


def torus_chain(genus=2, h=0.06, big=1.0, small=0.35):
    """A smooth closed surface of the given genus: `genus` tori in a row, each meeting the next at one
    junction (centres 2 * big apart, joined by a smooth union), meshed by marching tetrahedra."""
    centres = np.array([[2.0 * big * i, 0.0, 0.0] for i in range(genus)])

    def f(p):
        d = []
        for c in centres:
            q = p - c
            ring = np.hypot(q[..., 0], q[..., 1]) - big
            d.append(np.hypot(ring, q[..., 2]) - small)
        out, k = d[0], 0.25
        for e in d[1:]:  # polynomial smooth minimum
            w = np.clip(0.5 + 0.5 * (e - out) / k, 0.0, 1.0)
            out = e * (1 - w) + out * w - k * w * (1 - w)
        return out

    pad = small + 0.3
    lo = [-big - pad, -big - pad, -small - 0.3]
    hi = [2.0 * big * (genus - 1) + big + pad, big + pad, small + 0.3]
    return implicit_surface(f, lo, hi, h)


PROCEDURAL = {"sphere": sphere, "torus": torus, "cylinder": cylinder,
              "genus 2": lambda: torus_chain(2), "genus 3": lambda: torus_chain(3)}


# Crease-rich solids: every sharp edge is a mesh edge, as in a CAD export. Built from planar pieces
# (quad grids, triangle grids) whose shared edges carry the same samples, welded into one mesh.

def _quad_grid(a, b, c, d, nu, nv):
    """Bilinear grid on the planar quad a, b, c, d (in order): nu x nv quads, 2 triangles each."""
    a, b, c, d = (np.asarray(p, float) for p in (a, b, c, d))
    s, t = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    s, t = s[..., None], t[..., None]
    p = (1 - s) * (1 - t) * a + s * (1 - t) * b + s * t * c + (1 - s) * t * d
    idx = lambda i, j: i * (nv + 1) + j
    f = [tri for i in range(nu) for j in range(nv)
         for tri in ((idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)), (idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)))]
    return p.reshape(-1, 3), np.array(f, np.int64)


def _triangle_grid(a, b, c, n):
    """The triangle a, b, c split into n * n similar triangles."""
    a, b, c = (np.asarray(p, float) for p in (a, b, c))
    index, pts = {}, []
    for i in range(n + 1):
        for j in range(n + 1 - i):
            index[i, j] = len(pts)
            pts.append(a + (b - a) * i / n + (c - a) * j / n)
    f = []
    for i in range(n):
        for j in range(n - i):
            f.append((index[i, j], index[i + 1, j], index[i, j + 1]))
            if i + j < n - 1:
                f.append((index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]))
    return np.array(pts), np.array(f, np.int64)


def _weld(pieces, outward):
    """Concatenates (vertices, faces) pieces, merges coincident vertices and orients every face so
    that its normal agrees with outward(centroid, normal) > 0."""
    vs, fs, base = [], [], 0
    for v, f in pieces:
        vs.append(v)
        fs.append(f + base)
        base += len(v)
    v = np.concatenate(vs)
    f = np.concatenate(fs)
    key = np.round(v * 1e7).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    v, f = v[first], inverse.reshape(-1)[f]
    p = v[f]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = outward(p.mean(axis=1), n) < 0
    f[flip] = f[flip][:, ::-1]
    return v, f


def _convex_outward(c, n):
    return np.einsum("ij,ij->i", c, n)


def _axis_squares(offset, half, n):
    """The six axis-aligned rectangles at +-offset[axis] along each axis, spanning +-half in the two
    other axes, as n x n quad grids."""
    pieces = []
    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for sign in (-1, 1):
            corners = []
            for su, sw in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[w] = sign * offset[axis], su * half[u], sw * half[w]
                corners.append(p)
            pieces.append(_quad_grid(*corners, n, n))
    return pieces


def box(n=8, size=(2.0, 2.0, 2.0)):
    """Axis-aligned box centred at the origin, n quads along every edge of each side: 12 feature
    edges, 8 corners."""
    h = np.asarray(size, float) / 2
    return _weld(_axis_squares(h, h, n), _convex_outward)


def capped_cylinder(n=64, rows=16, rings=8, radius=1.0, height=2.0):
    """Closed cylinder: the side as n x rows quads, each cap as rings of triangles; two circular
    feature lines (90 degrees) and no corners."""
    pieces = []
    z0, z1 = -height / 2, height / 2
    angle = 2 * np.pi * np.arange(n + 1) / n
    ring = np.stack([radius * np.cos(angle), radius * np.sin(angle)], -1)
    for i in range(n):
        a, b = ring[i], ring[i + 1]
        pieces.append(_quad_grid((*a, z0), (*b, z0), (*b, z1), (*a, z1), rings, rows))
        for z in (z0, z1):
            # The cap's sector i as a triangle grid from the centre.
            pieces.append(_triangle_grid((0, 0, z), (*a, z), (*b, z), rings))
    return _weld(pieces, _convex_outward)


def _voxel_surface(occupied, n):
    """The boundary of a union of unit voxels (occupied[x, y, z] true), each voxel side an n x n grid."""
    occ = np.pad(np.asarray(occupied, bool), 1)
    pieces, normals = [], []
    for x, y, z in np.argwhere(occ):
        for axis in range(3):
            for sign in (-1, 1):
                q = [x, y, z]
                q[axis] += sign
                if occ[tuple(q)]:
                    continue
                u, w = (axis + 1) % 3, (axis + 2) % 3
                corners = []
                for su, sw in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = np.array([x - 1, y - 1, z - 1], float)
                    p[axis] += 1 if sign > 0 else 0
                    p[u] += su
                    p[w] += sw
                    corners.append(p)
                pv, pf = _quad_grid(*corners, n, n)
                pieces.append((pv, pf))
                normal = np.zeros(3)
                normal[axis] = sign
                normals.append(np.repeat(normal[None], len(pf), 0))
    face_normals = np.concatenate(normals)
    return _weld(pieces, lambda c, nn: np.einsum("ij,ij->i", face_normals, nn))


def notched_box(n=4):
    """A 4 x 3 x 2 block with a 2 x 1 x 1 notch cut from one top edge: 18 feature edges, concave ones
    among them, and corners where three meet."""
    occ = np.ones((4, 3, 2), bool)
    occ[1:3, 2:, 1:] = False
    return _voxel_surface(occ, n)


def bevelled_cube(n=8, k=2, width=0.3):
    """A cube of side 2 with every edge chamfered by a one-segment bevel of `width` (Blender's Bevel
    with one segment): 6 squares, 12 chamfer strips, 8 corner triangles; 48 feature edges at 45
    degrees, 24 corners. n quads along a square's side, k across a chamfer."""
    a = 1.0 - width
    pieces = _axis_squares(np.ones(3), np.full(3, a), n)
    for axis in range(3):  # chamfer strips along `axis`, between the sides of the two other axes
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for su in (-1, 1):
            for sw in (-1, 1):
                def point(t, s_u, s_w):
                    p = np.zeros(3)
                    p[axis], p[u], p[w] = t, s_u, s_w
                    return p
                pieces.append(_quad_grid(point(-a, su, sw * a), point(a, su, sw * a), point(a, su * a, sw),
                                         point(-a, su * a, sw), n, k))
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                pieces.append(_triangle_grid((sx, sy * a, sz * a), (sx * a, sy, sz * a), (sx * a, sy * a, sz), k))
    return _weld(pieces, _convex_outward)


CREASE = {"box": box, "capped_cylinder": capped_cylinder, "notched_box": notched_box, "bevelled_cube": bevelled_cube}
