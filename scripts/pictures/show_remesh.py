#!/usr/bin/env python3
"""Renders a remeshed base so that a person can judge it (docs/design.md "Surface side: remeshing").

    show_remesh.py MESH OUT.png [--data DIR] [--faces N] [--seed S] [--mode auto|off] [--features auto|off]
                   [--before] [--levels K]

MESH is an OBJ or OFF file (a bare file name that is not here is looked up in DIR/meshes, DIR given by
--data or $SURFSYNTH_DATA), or one of the procedural names sphere, torus, cylinder, box,
capped_cylinder, notched_box, bevelled_cube. Faces are painted by their 2-colouring (light / dark), or,
without one, grey with the faces around odd vertices highlighted (valence 5 blue, 7 red). Vertices of
valence other than 6 are dotted: 4 green, 8 magenta, 5 blue, 7 red, 10 and up black. Feature lines are
drawn in orange and their corners as black squares. A red ring marks where the Hausdorff distance to the
input is reached. Four views side by side, flat shaded, painter's algorithm. --before adds a row of the
input (its feature lines as found) above; --levels K draws the finest of K subdivided levels (no
edges) in place of the base, to judge the creases."""
from __future__ import annotations

import argparse
import os
import pathlib
import sys

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
import script_env  # noqa: E402,F401  (scripts/common, tests/support, the built package)
from meshio_lite import read_mesh  # noqa: E402
from picture_panels import captioned, side_by_side, stacked  # noqa: E402
from surface_fixtures import CREASE, PROCEDURAL  # noqa: E402
import data_dir  # noqa: E402

DOT = {3: (255, 200, 0), 4: (0, 170, 0), 5: (40, 80, 255), 7: (230, 30, 30), 8: (200, 0, 200)}


def load(name, data=None):
    if name in PROCEDURAL:
        return PROCEDURAL[name]()
    if name in CREASE:
        return CREASE[name]()
    if not os.path.exists(name) and os.path.basename(name) == name:
        meshes = data_dir.folder(data, "meshes")
        if meshes is None:
            raise SystemExit(f"show_remesh: {name} is not here and no data folder is given (--data DIR or "
                             "$SURFSYNTH_DATA)")
        name = str(meshes / name)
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


def render(vertices, faces, face_rgb, dots, yaw, pitch, size=480, mark=None, lines=None, corners=None, outline=True):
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
        draw.polygon(pts, fill=tuple(int(x) for x in np.clip(c, 0, 255)), outline=(60, 60, 60) if outline else None)
    # Dots on visible defect vertices: those of a front-facing face, drawn after the faces.
    front = np.zeros(len(vertices), bool)
    front[faces[facing].ravel()] = True
    depth_order = np.argsort(p[:, 2])
    for v in depth_order:
        if v in dots and front[v]:
            x, y = xy[v]
            r = 2.5 * scale
            draw.ellipse([x - r, y - r, x + r, y + r], fill=dots[v])
    if lines is not None and len(lines):  # feature lines on front-facing faces
        seen = {tuple(sorted((int(a), int(b)))) for f in np.flatnonzero(facing)
                for a, b in ((faces[f, 0], faces[f, 1]), (faces[f, 1], faces[f, 2]), (faces[f, 2], faces[f, 0]))}
        for a, b in lines:
            if (min(a, b), max(a, b)) in seen:
                draw.line([tuple(xy[a]), tuple(xy[b])], fill=(255, 130, 0), width=3 * scale)
    if corners is not None:
        for v in corners:
            if front[v]:
                x, y = xy[v]
                r = 3.5 * scale
                draw.rectangle([x - r, y - r, x + r, y + r], fill=(0, 0, 0))
    if mark is not None:  # a ring, drawn over everything (the place may be hidden in this view)
        x, y = to_screen((np.asarray(mark, dtype=float) - centre) @ turn)
        r = 9 * scale
        draw.ellipse([x - r, y - r, x + r, y + r], outline=(230, 0, 0), width=2 * scale)
    return img.resize((size, size), Image.LANCZOS)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("out")
    data_dir.add_argument(ap)
    ap.add_argument("--faces", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mode", default="auto", choices=["auto", "off"])
    ap.add_argument("--features", default="auto", choices=["auto", "off"])
    ap.add_argument("--before", action="store_true", help="a row of the input with its feature lines above")
    ap.add_argument("--levels", type=int, default=1, help="draw the finest of this many levels")
    ap.add_argument("--size", type=int, default=480)
    args = ap.parse_args(argv)

    import surfsynth.surface as surface

    v, f = load(args.mesh, args.data)
    v, f = np.asarray(v, float), np.asarray(f, np.int64)
    h = None
    if args.levels > 1:  # the hierarchy's own base: one remesh serves both
        h = surface.surface_hierarchy(v, f, levels=args.levels, base_faces=args.faces, seed=args.seed,
                                      two_colourable=args.mode, features=args.features)
        r = h.remesh
    else:
        r = surface.remesh(v, f, args.faces, seed=args.seed, two_colourable=args.mode, features=args.features)
    verts, faces = r.vertices, r.faces.astype(np.int64)
    val, boundary = valences(faces, len(verts))
    if r.parity is not None:
        face_rgb = np.where(r.parity[:, None] == 0, [[235, 235, 225]], [[120, 150, 205]]).astype(float)
    else:
        face_rgb = np.full((len(faces), 3), 215.0)
        odd = (~boundary) & (val % 2 == 1)
        for k, rgb in ((5, (150, 170, 255)), (7, (255, 150, 150))):
            hit = np.any((val[faces] == k) & odd[faces], axis=1)
            face_rgb[hit] = rgb
    dots = {int(i): DOT.get(int(val[i]), (0, 0, 0)) for i in np.nonzero((~boundary) & (val != 6))[0]}
    views = [(0.0, 0.0), (np.pi / 2, 0.0), (np.pi, 0.0), (0.6, -1.1)]
    s = r.stats
    lines, corners = r.feature_edges, r.corners
    if h is None:
        panels = [render(verts, faces, face_rgb, dots, yaw, pitch, args.size, s["hausdorff_at"], lines, corners)
                  for yaw, pitch in views]
    else:  # the finest subdivided level, flat shaded without edges
        fv, ff = h.vertices(args.levels - 1), h.faces(args.levels - 1).astype(np.int64)
        grey = np.full((len(ff), 3), 225.0)
        panels = [render(fv, ff, grey, {}, yaw, pitch, args.size, None, h.crease_edges(args.levels - 1), None,
                         outline=False) for yaw, pitch in views]
    hist = {k: c for k, c in enumerate(s["valence_interior"]) if c}
    level_text = f"  level {args.levels - 1} of the hierarchy" if args.levels > 1 else ""
    line1 = (f"{os.path.basename(args.mesh)}  {len(faces)} faces{level_text}  mode {args.mode}  features {args.features}  "
             f"2-colourable {s['two_colourable']}  "
             f"genus {s['genus_out']}  loops {s['boundary_loops_out']}  {s['seconds']:.2f} s   "
             f"(faces: light/dark = colouring; dots: valence 4 green, 8 magenta, 5 blue, 7 red)")
    line2 = (f"valence6 {100 * s['valence6_fraction']:.1f}%  min angle {s['min_angle_deg']:.1f}  "
             f"p1 {s['angle_p1_deg']:.1f}  area CV {s['area_cv']:.3f}  Hausdorff {100 * s['hausdorff_rel']:.2f}% "
             f"mean {100 * s['hausdorff_mean_rel']:.3f}% (red ring: where)  interior valences {hist}")
    if s["feature_edges_in"]:
        line2 += (f"\nfeature edges {s['feature_edges_in']} in, {s['feature_edges_out']} out (orange); corners "
                  f"{s['corners_out']} of {s['corners_in']} kept (black); away from lines min angle "
                  f"{s['smooth_min_angle_deg']:.1f} p1 {s['smooth_angle_p1_deg']:.1f} area CV {s['smooth_area_cv']:.3f}; "
                  f"at lines min {s['feature_min_angle_deg']:.1f} p1 {s['feature_angle_p1_deg']:.1f}")
    text = line1 + "\n" + line2
    blank = lambda t: captioned(Image.new("RGB", (side_by_side(panels).width, 1), (255, 255, 255)), t)
    rows = [blank(line1), blank(line2), side_by_side(panels)]
    if args.before:  # the input as given, with the lines the remesher kept
        from crease_measures import dihedral_edges  # the 40-degree test on the input itself
        sharp = dihedral_edges(v, f)
        grey = np.full((len(f), 3), 225.0)
        before = [render(v, f, grey, {}, yaw, pitch, args.size, None, sharp, None, outline=len(f) < 20000)
                  for yaw, pitch in views]
        rows = [blank(f"input: {len(f)} faces, {len(sharp)} edges sharper than 40 degrees (orange)"),
                side_by_side(before)] + rows
    if r.notes:
        rows.append(blank("; ".join(r.notes)))
    out = stacked(rows, gap=0)
    out.save(args.out)
    print(text)
    for n in r.notes:
        print("note:", n)


if __name__ == "__main__":
    main()
