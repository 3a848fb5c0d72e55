"""Hard-surface objects in Blender: sharp edges (detected, or marked by the user) come back sharp on the
result object, a non-manifold edge on the same object is repaired, and the original is untouched."""
import bmesh
import bpy
import numpy as np

from conftest import FAST, active, make_sample_image, mesh_fingerprint


def corner_normals(mesh):
    """(loops, 3) shading normals of a mesh (Blender 4.1+: corner_normals; before: split normals)."""
    count = len(mesh.loops)
    values = np.empty(count * 3, dtype=np.float32)
    if hasattr(mesh, "corner_normals"):
        mesh.corner_normals.foreach_get("vector", values)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", values)
    return values.reshape(-1, 3)


def normals_per_vertex(mesh):
    """{vertex: the distinct shading normals of its corners}, rounded."""
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    normals = np.round(corner_normals(mesh), 3)
    out = {}
    for v, n in zip(loops, map(tuple, normals)):
        out.setdefault(int(v), set()).add(n)
    return out


def local_vertices(mesh):
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def run(addon, scene, obj, **overrides):
    active(obj)
    settings = scene.surfsynth
    settings.sample_image = make_sample_image()
    for name, value in {**FAST, "levels": 2, "scale": 2.0, **overrides}.items():
        setattr(settings, name, value)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    last = addon.operators.last_run
    assert "error" not in last, last.get("error")
    return bpy.data.objects[obj.name + ".surfsynth"], last["result"], last["info"]


def test_cube_edges_come_back_sharp(addon, scene):
    """The default cube's twelve edges are found (90 degrees): the result keeps them on the cube's
    edges and shades them sharp, while its flat sides stay smooth inside."""
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = bpy.context.active_object
    before = mesh_fingerprint(cube)
    new, result, _ = run(addon, scene, cube)
    stats = result.stats["remesh"]
    assert stats["feature_edges_in"] == 12 and stats["corners_out"] == stats["corners_in"] == 8
    assert len(result.feature_edges) > 12
    p = local_vertices(new.data)
    crease_vertices = np.unique(result.feature_edges)
    on_edge = (np.abs(np.abs(p[crease_vertices]) - 1) < 1e-5).sum(axis=1) >= 2
    assert on_edge.all()
    assert np.abs(np.abs(p).max(axis=1) - 1).max() < 1e-5  # the sides stay flat
    normals = normals_per_vertex(new.data)
    assert all(len(normals[int(v)]) >= 2 for v in crease_vertices)  # split across the crease
    inside = np.flatnonzero((np.abs(np.abs(p) - 1) < 1e-5).sum(axis=1) == 1)
    assert len(inside) > 10 and all(len(normals[int(v)]) == 1 for v in inside)  # smooth on the flat parts
    assert mesh_fingerprint(cube) == before


def test_marked_sharp_edges_and_a_non_manifold_edge(addon, scene):
    """A smooth UV sphere whose equator the user marked sharp (nothing is sharp there by angle) and
    with a fin on one edge (a non-manifold edge): it textures without error, the repair is noted, the
    equator is a feature line of the result, shaded sharp, and the original is unchanged."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    mesh = sphere.data
    equator = 0
    for edge in mesh.edges:
        a, b = (mesh.vertices[i].co for i in edge.vertices)
        if abs(a.z) < 1e-6 and abs(b.z) < 1e-6:
            edge.use_edge_sharp = True
            equator += 1
    assert equator == 32
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.edges.ensure_lookup_table()
    top = max(bm.edges, key=lambda e: min(v.co.z for v in e.verts))  # an edge near the pole
    a, b = top.verts
    tip = bm.verts.new((a.co + b.co) * 0.8)
    bm.faces.new((a, b, tip))
    # A loose edge marked sharp (no face on it): not a crease, and no error either.
    bm.verts.ensure_lookup_table()
    loose = bm.edges.new((bm.verts.new((3.0, 0.0, 0.0)), bm.verts.new((3.0, 1.0, 0.0))))
    loose.smooth = False
    bm.to_mesh(mesh)
    bm.free()
    before = mesh_fingerprint(sphere)
    new, result, info = run(addon, scene, sphere, features="EDGES")
    assert any("non-manifold" in n for n in info["notes"]), info["notes"]
    assert any("32 edges marked sharp" in n for n in info["notes"]), info["notes"]
    stats = result.stats["remesh"]
    assert stats["feature_edges_in"] == 32
    p = local_vertices(new.data)
    line = np.unique(result.feature_edges)
    assert len(line) >= 16 and np.abs(p[line, 2]).max() < 1e-5
    normals = normals_per_vertex(new.data)
    assert all(len(normals[int(v)]) >= 2 for v in line)
    assert mesh_fingerprint(sphere) == before
    # Off: the same sphere has no feature lines and is smooth everywhere.
    _, plain, _ = run(addon, scene, sphere, features="OFF")
    assert plain.stats["remesh"]["feature_edges_in"] == 0 and len(plain.feature_edges) == 0


def test_smooth_by_angle_marks_are_shading_not_creases(addon, scene):
    """Shade Smooth by Angle (Blender 4.1+; by hand in 3.x) marks every edge of Suzanne over 30
    degrees sharp: shading, not lines the user chose. In Auto they go to the detection, which finds
    no crease on her (a smooth low-poly model), as with no marks; the note says so."""
    bpy.ops.mesh.primitive_monkey_add()
    monkey = bpy.context.active_object
    if bpy.app.version >= (4, 1, 0):
        bpy.ops.object.shade_smooth_by_angle(angle=np.radians(30.0))
    else:
        mesh = monkey.data
        bm = bmesh.new()
        bm.from_mesh(mesh)
        for e in bm.edges:
            e.smooth = not (len(e.link_faces) == 2 and e.calc_face_angle() > np.radians(30.0))
        bm.to_mesh(mesh)
        bm.free()
    marked = sum(1 for e in monkey.data.edges if e.use_edge_sharp)
    assert marked > 100
    before = mesh_fingerprint(monkey)
    _, result, info = run(addon, scene, monkey)
    assert result.stats["remesh"]["feature_edges_in"] == 0
    assert any("smooth-by-angle" in n for n in info["notes"]), info["notes"]
    assert not any("edges marked sharp" in n for n in info["notes"]), info["notes"]
    assert mesh_fingerprint(monkey) == before
