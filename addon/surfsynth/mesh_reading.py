"""Meshes out of Blender (main thread): the evaluated mesh in world space with its UVs, tangent frames
and the edges marked sharp or creased; the original mesh for estimates. Bulk data
moves only through ``foreach_get``.
"""
import numpy as np


def world_matrix(obj):
    return np.array(obj.matrix_world, dtype=np.float64)


def _to_world(local, matrix):
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def mesh_triangles(obj, depsgraph, uv_name=None):
    """The evaluated mesh of `obj` (modifiers applied) as world-space triangles: n-gons are split by
    Blender's own loop triangulation and the winding is kept counter-clockwise seen from outside even
    under a mirroring transform. Returns (vertices (V, 3) float64, faces (F, 3) int64, uvs) where
    uvs is (F, 3, 2) float32 per face corner from the UV map `uv_name`, or None."""
    t = evaluated_triangles(obj, depsgraph, uv_name)
    return t["vertices"], t["faces"], t["uvs"]


def evaluated_triangles(obj, depsgraph, uv_name=None, tangent_frames=False):
    """mesh_triangles as a dict {"vertices", "faces", "uvs"}, "sharp_edges" (E, 2) int64 vertex pairs of
    the edges marked sharp or given a crease (the lines a user wants kept sharp), "crease_edges" those
    with a crease, "sharp_by_angle" (marked_sharp_edges), and, with
    tangent_frames, the corners' world-space frames for normal maps: "tangents" (F, 3, 4) MikkTSpace tangent and bitangent sign as
    Blender computes them for `uv_name` (None when Blender cannot: n-gons; the core then derives them
    from the UVs, and "notes" says so) and "normals" (F, 3, 3) the shading normals (flat or smooth as
    the mesh is shaded, custom normals included)."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    out = {"uvs": None, "tangents": None, "normals": None, "notes": []}
    try:
        mesh.calc_loop_triangles()
        local = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", local)
        faces = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", faces)
        loops = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("loops", loops)
        if uv_name is not None:
            layer = mesh.uv_layers.get(uv_name)
            if layer is None:
                raise ValueError(f"the evaluated mesh of {obj.name!r} has no UV map {uv_name!r}")
            corner_uvs = np.empty(len(mesh.loops) * 2, dtype=np.float32)
            layer.data.foreach_get("uv", corner_uvs)
            out["uvs"] = corner_uvs.reshape(-1, 2)[loops].reshape(-1, 3, 2)
        if tangent_frames:
            out["tangents"], out["normals"] = _corner_frames(mesh, uv_name, loops, out["notes"])
        out["sharp_edges"], out["crease_edges"], out["sharp_by_angle"] = marked_sharp_edges(mesh)
    finally:
        obj_eval.to_mesh_clear()
    matrix = world_matrix(obj)
    out["vertices"] = _to_world(local.reshape(-1, 3).astype(np.float64), matrix)
    out["faces"] = faces.reshape(-1, 3).astype(np.int64)
    linear = matrix[:3, :3]
    mirrored = np.linalg.det(linear) < 0
    if out["normals"] is not None:  # normals transform by the inverse transpose, tangents as positions
        normals = out["normals"] @ np.linalg.inv(linear)
        out["normals"] = (normals / np.maximum(np.linalg.norm(normals, axis=2, keepdims=True), 1e-30)).astype(np.float32)
    if out["tangents"] is not None:
        tangents = out["tangents"]
        tangents[:, :, :3] = tangents[:, :, :3] @ linear.T
        if mirrored:  # a mirror turns n x t against the mirrored bitangent
            tangents[:, :, 3] *= -1
    if mirrored:
        out["faces"] = out["faces"][:, ::-1]
        for key in ("uvs", "tangents", "normals"):
            if out[key] is not None:
                out[key] = np.ascontiguousarray(out[key][:, ::-1])
    return out


def _edge_flags(mesh, attribute, legacy):
    """Per edge: the attribute's values (Blender 4: "sharp_edge", "crease_edge"), or the MeshEdge
    property of Blender 3.x (use_edge_sharp, crease); zeros when the mesh has neither."""
    count = len(mesh.edges)
    layer = mesh.attributes.get(attribute)
    if layer is not None and layer.domain == 'EDGE' and len(layer.data) == count:
        values = np.empty(count, dtype=np.float32 if layer.data_type == 'FLOAT' else bool)
        layer.data.foreach_get("value", values)
        return values.astype(np.float32)
    if count and hasattr(mesh.edges[0], legacy):
        values = np.empty(count, dtype=np.float32 if legacy == "crease" else bool)
        mesh.edges.foreach_get(legacy, values)
        return values.astype(np.float32)
    return np.zeros(count, dtype=np.float32)


def marked_sharp_edges(mesh):
    """The user's marks, as (E, 2) int64 vertex pairs: (the edges marked sharp (Mark Sharp) or with an
    edge crease, the edges with a crease only, the angle in degrees when the sharp marks are exactly
    the edges sharper than it, else None)."""
    count = len(mesh.edges)
    if count == 0:
        none = np.zeros((0, 2), dtype=np.int64)
        return none, none, None
    sharp = _edge_flags(mesh, "sharp_edge", "use_edge_sharp") > 0
    creased = _edge_flags(mesh, "crease_edge", "crease") > 0
    pairs = np.empty(count * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", pairs)
    pairs = pairs.reshape(-1, 2).astype(np.int64)
    return pairs[sharp | creased], pairs[creased], _marked_by_angle(mesh, sharp)


def _marked_by_angle(mesh, sharp):
    """The angle (degrees) above which every edge between two faces is marked sharp and below which
    none is, when `sharp` is such a set: what Shade Smooth by Angle and Auto Smooth write (Blender
    4.1+ marks "sharp_edge" on every edge over 30 degrees), shading rather than a user's choice of
    lines. None otherwise (hand-picked marks: some marked edge is flatter than an unmarked one)."""
    if not sharp.any() or len(mesh.polygons) == 0:
        return None
    normals = np.empty(len(mesh.polygons) * 3, dtype=np.float32)
    mesh.polygons.foreach_get("normal", normals)
    normals = normals.reshape(-1, 3).astype(np.float64)
    totals = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", totals)
    edge_of_loop = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("edge_index", edge_of_loop)
    polygon_of_loop = np.repeat(np.arange(len(totals)), totals)
    order = np.argsort(edge_of_loop, kind="stable")
    edges, polygons = edge_of_loop[order], polygon_of_loop[order]
    uses = np.bincount(edges, minlength=len(sharp))
    first = np.searchsorted(edges, np.arange(len(sharp)))
    between = np.flatnonzero(uses == 2)  # edges between two faces
    if len(between) == 0:
        return None
    a, b = polygons[first[between]], polygons[first[between] + 1]
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normals[a], normals[b]), -1.0, 1.0)))
    marked = sharp[between]
    if not marked.any() or angle[marked].min() < 1.0:  # a mark on a flat edge is a choice
        return None
    if (~marked).any() and angle[~marked].max() >= angle[marked].min() - 1e-3:
        return None
    return float(angle[marked].min())


def _corner_frames(mesh, uv_name, loops, notes):
    """(tangents (F, 3, 4), normals (F, 3, 3)) in the object's space for the triangles' loops."""
    count = len(mesh.loops)
    if hasattr(mesh, "corner_normals"):  # Blender 4.1 and later
        normals = np.empty(count * 3, dtype=np.float32)
        mesh.corner_normals.foreach_get("vector", normals)
    else:
        mesh.calc_normals_split()
        normals = np.empty(count * 3, dtype=np.float32)
        mesh.loops.foreach_get("normal", normals)
    normals = normals.reshape(-1, 3)[loops].reshape(-1, 3, 3)
    tangents = None
    try:
        mesh.calc_tangents(uvmap=uv_name)
    except RuntimeError as exc:
        notes.append(f"normal map tangents from the UV map, not MikkTSpace ({str(exc).strip()})")
    else:
        values = np.empty(count * 3, dtype=np.float32)
        mesh.loops.foreach_get("tangent", values)
        signs = np.empty(count, dtype=np.float32)
        mesh.loops.foreach_get("bitangent_sign", signs)
        tangents = np.concatenate([values.reshape(-1, 3), signs[:, None]], axis=1)[loops].reshape(-1, 3, 4)
        tangents = tangents.astype(np.float64)
    return tangents, normals.astype(np.float64)


def original_triangles(obj):
    """The original (unevaluated) mesh in world space, its polygons as triangle fans: enough for area
    estimates, and far cheaper than evaluating the modifiers. Returns (vertices, faces)."""
    mesh = obj.data
    local = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", local)
    return _to_world(local.reshape(-1, 3), world_matrix(obj)), _fan_triangles(mesh)


def _fan_triangles(mesh):
    count = len(mesh.polygons)
    starts = np.empty(count, dtype=np.int64)
    totals = np.empty(count, dtype=np.int64)
    mesh.polygons.foreach_get("loop_start", starts)
    mesh.polygons.foreach_get("loop_total", totals)
    corners = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corners)
    per_polygon = np.maximum(totals - 2, 0)
    polygon = np.repeat(np.arange(count), per_polygon)
    first = np.cumsum(per_polygon) - per_polygon
    step = np.arange(len(polygon)) - np.repeat(first, per_polygon) + 1
    base = starts[polygon]
    return np.stack([corners[base], corners[base + step], corners[base + step + 1]], axis=1)
