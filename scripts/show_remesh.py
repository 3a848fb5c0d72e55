#!/usr/bin/env python3
"""Renders a remeshed base so that a person can judge it (issue 3, item 4).

    show_remesh.py MESH OUT.png [--faces N] [--seed S] [--mode auto|off]

MESH is an OBJ or OFF file, or one of the procedural names sphere, torus, cylinder. Faces are painted
by their 2-colouring (light / dark), or, without one, grey with the faces around odd vertices
highlighted (valence 5 blue, 7 red). Vertices of valence other than 6 are dotted: 4 green, 8 magenta,
5 blue, 7 red, 10 and up black. A red ring marks where the Hausdorff distance to the input is reached.
Four views side by side, flat shaded, painter's algorithm."""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from meshio_lite import read_mesh  # noqa: E402
from pictures import captioned, side_by_side, stacked  # noqa: E402
from surface_fixtures import PROCEDURAL  # noqa: E402

DOT = {3: (255, 200, 0), 4: (0, 170, 0), 5: (40, 80, 255), 7: (230, 30, 30), 8: (200, 0, 200)}


def load(name):
    if name in PROCEDURAL:
        return PROCEDURAL[name]()
    return read_mesh(name)


def rotation(yaw, pitch):
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    return rx @ ry


def valences(faces, n):
    """Valence per vertex (edges) and a boundary flag."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    val = np.bincount(uniq.ravel(), minlength=n)
    boundary = np.zeros(n, bool)
    boundary[uniq[count == 1].ravel()] = True
    return val, boundary


def render(vertices, faces, face_rgb, dots, yaw, pitch, size=480, mark=None):
    scale = 2  # super-sampling
    big = size * scale
    centre, turn = vertices.mean(0), rotation(yaw, pitch).T
    p = (vertices - centre) @ turn
    radius = np.max(np.linalg.norm(p[:, :2], axis=1)) * 1.05

    def to_screen(q):  # view-space points (..., 3) -> pixel coordinates (..., 2), y down
        s = q[..., :2] / radius * (big / 2) + big / 2
        s[..., 1] = big - s[..., 1]
        return s

    xy = to_screen(p)
    tri = p[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    light = np.array([0.3, 0.4, 1.0]) / np.linalg.norm([0.3, 0.4, 1.0])
    facing = normal[:, 2] > 0
    shade = 0.35 + 0.65 * np.abs(normal @ light)
    img = Image.new("RGB", (big, big), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    for f in np.argsort(tri[:, :, 2].mean(1)):  # far to near
        c = face_rgb[f] * shade[f] * (1.0 if facing[f] else 0.55)
        pts = [tuple(xy[v]) for v in faces[f]]
        draw.polygon(pts, fill=tuple(int(x) for x in np.clip(c, 0, 255)), outline=(60, 60, 60))
    # Dots on visible defect vertices: those of a front-facing face, drawn after the faces.
    front = np.zeros(len(vertices), bool)
    front[faces[facing].ravel()] = True
    depth_order = np.argsort(p[:, 2])
    for v in depth_order:
        if v in dots and front[v]:
            x, y = xy[v]
            r = 2.5 * scale
            draw.ellipse([x - r, y - r, x + r, y + r], fill=dots[v])
    if mark is not None:  # a ring, drawn over everything (the place may be hidden in this view)
        x, y = to_screen((np.asarray(mark, dtype=float) - centre) @ turn)
        r = 9 * scale
        draw.ellipse([x - r, y - r, x + r, y + r], outline=(230, 0, 0), width=2 * scale)
    return img.resize((size, size), Image.LANCZOS)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("out")
    ap.add_argument("--faces", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mode", default="auto", choices=["auto", "off"])
    ap.add_argument("--size", type=int, default=480)
    args = ap.parse_args(argv)

    import surfsynth.surface as surface

    v, f = load(args.mesh)
    r = surface.remesh(v, f, args.faces, seed=args.seed, two_colourable=args.mode)
    verts, faces = r.vertices, r.faces.astype(np.int64)
    val, boundary = valences(faces, len(verts))
    if r.colors is not None:
        face_rgb = np.where(r.colors[:, None] == 0, [[235, 235, 225]], [[120, 150, 205]]).astype(float)
    else:
        face_rgb = np.full((len(faces), 3), 215.0)
        odd = (~boundary) & (val % 2 == 1)
        for k, rgb in ((5, (150, 170, 255)), (7, (255, 150, 150))):
            hit = np.any((val[faces] == k) & odd[faces], axis=1)
            face_rgb[hit] = rgb
    dots = {int(i): DOT.get(int(val[i]), (0, 0, 0)) for i in np.nonzero((~boundary) & (val != 6))[0]}
    views = [(0.0, 0.0), (np.pi / 2, 0.0), (np.pi, 0.0), (0.6, -1.1)]
    s = r.stats
    panels = [render(verts, faces, face_rgb, dots, yaw, pitch, args.size, s["hausdorff_at"]) for yaw, pitch in views]
    hist = {k: c for k, c in enumerate(s["valence_interior"]) if c}
    line1 = (f"{os.path.basename(args.mesh)}  {len(faces)} faces  mode {args.mode}  2-colourable {s['two_colourable']}  "
             f"genus {s['genus_out']}  loops {s['boundary_loops_out']}  {s['seconds']:.2f} s   "
             f"(faces: light/dark = colouring; dots: valence 4 green, 8 magenta, 5 blue, 7 red)")
    line2 = (f"valence6 {100 * s['valence6_fraction']:.1f}%  min angle {s['min_angle_deg']:.1f}  "
             f"p1 {s['angle_p1_deg']:.1f}  area CV {s['area_cv']:.3f}  Hausdorff {100 * s['hausdorff_rel']:.2f}% "
             f"mean {100 * s['hausdorff_mean_rel']:.3f}% (red ring: where)  interior valences {hist}")
    text = line1 + "\n" + line2
    blank = lambda t: captioned(Image.new("RGB", (side_by_side(panels).width, 1), (255, 255, 255)), t)
    rows = [blank(line1), blank(line2), side_by_side(panels)]
    if r.notes:
        rows.append(blank("; ".join(r.notes)))
    out = stacked(rows, gap=0)
    out.save(args.out)
    print(text)
    for n in r.notes:
        print("note:", n)


if __name__ == "__main__":
    main()
