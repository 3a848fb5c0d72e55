"""Sharp edges through remeshing and subdivision, measured on the result (scripts/measure/feature_report.py
and tests/python/test_features.py): the input's sharp edges, and how far the finest level stands off
the creases and the smooth parts."""
import time

import numpy as np


def dihedral_edges(v, f, angle_deg=40.0):
    """Interior edges whose faces' normals differ by more than angle_deg: (E, 2) vertex pairs."""
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    half = np.stack([f, np.roll(f, -1, axis=1)], -1).reshape(-1, 2)
    face = np.repeat(np.arange(len(f)), 3)
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, face = key[order], face[order]
    same = (key[1:] == key[:-1]).all(axis=1)
    i = np.flatnonzero(same)
    cos = np.einsum("ij,ij->i", n[face[i]], n[face[i + 1]])
    return key[i][cos < np.cos(np.radians(angle_deg))]


def summary(d, diagonal):
    if len(d) == 0:
        return None
    r = np.asarray(d) / diagonal
    return {"mean": float(r.mean()), "p95": float(np.percentile(r, 95)), "max": float(r.max()), "count": int(len(r))}


def measure(ss, name, v, f, base_faces, levels, features, seed=0):
    diagonal = float(np.linalg.norm(v.max(0) - v.min(0)))
    start = time.perf_counter()
    view = ss.surface_hierarchy(v, f, levels=levels, base_faces=base_faces, seed=seed, features=features)
    seconds = time.perf_counter() - start
    base = view.remesh
    s = base.stats
    fine_v, fine_f = view.vertices(levels - 1), view.faces(levels - 1).astype(np.int64)
    edges = dihedral_edges(v, f)
    row = {"mesh": name, "base_faces": base_faces, "levels": levels, "features": features,
           "seed": seed, "seconds": round(seconds, 2), "face_count": s["face_count"], "two_colourable": s["two_colourable"],
           "genus": s["genus_out"], "topology_kept": (s["genus_in"], s["boundary_loops_in"], s["components_in"]) ==
           (s["genus_out"], s["boundary_loops_out"], s["components_out"]),
           "input_sharp_edges": int(len(edges))}
    for k in ("feature_edges_in", "feature_edges_out", "corners_in", "corners_out", "hausdorff_rel",
              "hausdorff_mean_rel", "valence6_fraction", "area_cv", "min_angle_deg", "angle_p1_deg"):
        row[k] = s[k]
    # Shape apart (the core's stats): base faces touching a feature vertex, and the rest.
    for k in ("smooth_min_angle_deg", "smooth_angle_p1_deg", "smooth_area_cv"):
        row[k] = s[k]
    for k in ("feature_min_angle_deg", "feature_angle_p1_deg"):
        row[k] = s[k] if s["feature_edges_out"] else None
    areas = 0.5 * np.linalg.norm(np.cross(*(base.vertices[base.faces[:, k]] - base.vertices[base.faces[:, 0]]
                                            for k in (1, 2))), axis=1)
    # The crease stand-off of the finest level.
    mean_edge = float(np.sqrt(4 * areas.sum() / (np.sqrt(3) * len(base.faces))))
    if len(edges):
        t = np.linspace(0, 1, 5)[:, None, None]
        crease_points = (v[edges[:, 0]][None] * (1 - t) + v[edges[:, 1]][None] * t).reshape(-1, 3)
        crease_d, _ = ss._core.closest_points(fine_v, fine_f, crease_points)
        to_line, _ = ss._core.closest_points(v, edges.astype(np.int64), v)
        smooth_points = v[to_line > 2 * mean_edge]
    else:
        crease_d, smooth_points = [], v
    smooth_d, _ = ss._core.closest_points(fine_v, fine_f, smooth_points) if len(smooth_points) else ([], None)
    row["crease_standoff"] = summary(crease_d, diagonal)
    row["smooth_standoff"] = summary(smooth_d, diagonal)
    if row["crease_standoff"] and row["smooth_standoff"] and row["smooth_standoff"]["mean"] > 1e-7:
        row["crease_over_smooth"] = row["crease_standoff"]["mean"] / max(row["smooth_standoff"]["mean"], 1e-12)
    return row
