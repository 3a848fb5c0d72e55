"""The Blender side of the bad-input matrix (the Python API's is tests/python/test_bad_input.py):
bad meshes, samples and settings through the operator and through scripts/synthesize.py. Each row
says what goes in and what comes out: FINISHED (and the check), or an ERROR report (RuntimeError for
scripts) with a message fragment, the scene unchanged; for the CLI, exit code 2 and one line."""
import os
import re

import bpy
import numpy as np
import pytest

from conftest import FAST, active, make_sample_image, mesh_fingerprint, run_cli, save_sample_png, write_obj

# --- meshes built in Blender -------------------------------------------------------------------------------------


def _object(name, vertices, faces, edges=()):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], list(edges), [tuple(f) for f in faces])
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return active(obj)


def ico(subdivisions=2, **transform):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions, **transform)
    return active(bpy.context.active_object)


def ico_arrays():
    obj = ico()
    v = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", v)
    f = np.empty(len(obj.data.polygons) * 3, dtype=np.int64)
    obj.data.polygons.foreach_get("vertices", f)
    bpy.data.objects.remove(obj)
    return v.reshape(-1, 3), f.reshape(-1, 3)


def vertices_only():
    return _object("Points", ico_arrays()[0], [])


def loose_edges():
    return _object("Edges", [(0, 0, 0), (1, 0, 0), (1, 1, 0)], [], edges=[(0, 1), (1, 2)])


def one_triangle():
    return _object("Triangle", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)])


def nan_vertex():
    obj = ico()
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    co[4] = np.nan
    obj.data.vertices.foreach_set("co", co)
    obj.data.update()
    return obj


def fin():
    return _object("Fin", [(0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)],
                   [(0, 1, 2), (1, 0, 3), (0, 1, 4)])


def bowtie():
    return _object("Bowtie", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (-1, 0, 0), (-1, -1, 0)], [(0, 1, 2), (0, 3, 4)])


def with_sliver():
    v, f = ico_arrays()
    n = len(v)
    return _object("Sliver", np.vstack([v, [(2, 0, 0), (3, 0, 0), (4, 0, 0)]]), np.vstack([f, [(n, n + 1, n + 2)]]))


def flipped():
    v, f = ico_arrays()
    f[::2] = f[::2, ::-1]
    return _object("Flipped", v, f)


def tiny():
    obj = ico()
    obj.scale = (1e-6,) * 3
    return active(obj)


def huge():
    obj = ico()
    obj.scale = (1e6,) * 3
    return active(obj)


def two_sizes():
    v, f = ico_arrays()
    return _object("TwoSizes", np.vstack([v, v * 1e-3 + (3, 0, 0)]), np.vstack([f, f + len(v)]))


# --- samples -----------------------------------------------------------------------------------------------------

def one_pixel():
    return make_sample_image("one", pixels=np.full((1, 1, 3), 0.5, np.float32))


def very_wide():
    return make_sample_image("wide", pixels=np.random.default_rng(0).random((8, 200, 3)).astype(np.float32))


def constant():
    return make_sample_image("flat", pixels=np.full((32, 32, 3), 0.5, np.float32))


def missing_file(tmp_path):
    path = save_sample_png(str(tmp_path / "gone.png"))
    image = bpy.data.images.load(path)
    os.remove(path)
    image.reload()
    return image


def grey16_png(tmp_path):
    """A 16-bit grey PNG (written by hand: no Pillow in every runtime), loaded by Blender as a float image."""
    import struct
    import zlib

    ramp = (np.random.default_rng(3).random((32, 32)) * 65535).astype(">u2")
    raw = b"".join(b"\0" + row.tobytes() for row in ramp)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    path = str(tmp_path / "grey16.png")
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 32, 32, 16, 0, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    image = bpy.data.images.load(path)
    assert image.is_float and tuple(image.size) == (32, 32)
    return image


def default_sample(tmp_path):
    return make_sample_image()


WORKS = None
OPERATOR_ROWS = [
    # id, make the object, make the sample, settings, expected error fragment (None = FINISHED)
    ("mesh-vertices-only", vertices_only, default_sample, {}, "has no faces"),
    ("mesh-loose-edges", loose_edges, default_sample, {}, "has no faces"),
    ("mesh-one-triangle", one_triangle, default_sample, {}, WORKS),
    ("mesh-nan-vertex", nan_vertex, default_sample, {}, "NaN"),
    ("mesh-nonmanifold-edge", fin, default_sample, {}, WORKS),  # repaired: split into manifold pieces
    ("mesh-nonmanifold-vertex", bowtie, default_sample, {}, WORKS),
    ("mesh-zero-area-face", with_sliver, default_sample, {}, WORKS),  # repaired: the sliver is dropped
    ("mesh-flipped-faces", flipped, default_sample, {}, WORKS),
    ("mesh-scale-1e-6", tiny, default_sample, {}, WORKS),
    ("mesh-scale-1e6", huge, default_sample, {}, WORKS),
    ("mesh-components-1000x-apart", two_sizes, default_sample, {}, WORKS),
    ("sample-1x1", ico, one_pixel, {}, "too small"),
    ("sample-200x8", ico, very_wide, {}, "200 x 8 pixels is too small"),
    ("sample-constant", ico, constant, {}, WORKS),
    ("sample-file-gone", ico, missing_file, {}, "has no pixels"),
    ("sample-16-bit-grey", ico, grey16_png, {}, WORKS),
    ("levels-1", ico, default_sample, {"levels": 1}, WORKS),
    ("scale-billions-of-faces", ico, default_sample, {"scale": 1e5}, "the limit is"),
    ("sample-size-too-small", ico, default_sample, {"levels": 3, "max_size": 8}, "max_size 8 is below"),
]


def _call(make, tmp_path):
    return make(tmp_path) if make.__code__.co_argcount else make()


@pytest.mark.parametrize("row", OPERATOR_ROWS, ids=[r[0] for r in OPERATOR_ROWS])
def test_operator_bad_input(addon, scene, tmp_path, row):
    name, make_object, make_sample, overrides, fragment = row
    obj = make_object()
    settings = scene.surfsynth
    settings.sample_image = _call(make_sample, tmp_path)
    for key, value in {**FAST, "levels": 2, "scale": 2.0, **overrides}.items():
        setattr(settings, key, value)
        assert getattr(settings, key) == pytest.approx(value), f"{key} was clamped"
    before = mesh_fingerprint(obj)
    objects = set(bpy.data.objects)
    if fragment is WORKS:
        assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}, bpy.context.window_manager
        result = bpy.data.objects[obj.name + ".surfsynth"]
        colors = np.empty(len(result.data.color_attributes["surfsynth"].data) * 4, dtype=np.float32)
        result.data.color_attributes["surfsynth"].data.foreach_get("color", colors)
        assert len(colors) > 0 and np.isfinite(colors).all()
        if name == "sample-constant":
            assert np.ptp(colors.reshape(-1, 4)[:, :3], axis=0).max() < 1e-5
    else:
        with pytest.raises(RuntimeError, match=re.escape("SurfSynth: ") + ".*" + fragment):
            bpy.ops.surfsynth.synthesize()
        assert set(bpy.data.objects) == objects
    assert mesh_fingerprint(obj) == before, "the original changed"


# --- the CLI -----------------------------------------------------------------------------------------------------

def _off(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


CLI_ROWS = [
    # id, files to write {name: writer}, arguments, fragment of the one error line
    ("cli-obj-no-faces", lambda d: write_obj(f"{d}/m.obj", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], []),
     ["--mesh", "MESH"], "holds no faces"),
    ("cli-off-index-out-of-range", lambda d: _off(f"{d}/m.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                                                "3 0 1 2\n3 0 1 99\n"),
     ["--mesh", "MESH"], "vertex 99|outside|not a valid OFF"),
    ("cli-off-negative-index", lambda d: _off(f"{d}/m.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                                            "3 0 1 2\n3 0 -1 3\n"),
     ["--mesh", "MESH"], "vertex -1|outside|not a valid OFF"),
    ("cli-off-nan", lambda d: _off(f"{d}/m.off", "OFF\n4 4 0\nnan 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                                 "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"),
     ["--mesh", "MESH"], "NaN"),
    ("cli-sample-1x1", None, ["--primitive", "monkey", "--sample", "ONEPIXEL"], "too small"),
    ("cli-sample-not-an-image", None, ["--primitive", "monkey", "--sample", "TEXT"], "--sample: cannot read"),
    ("cli-scale-0", None, ["--primitive", "monkey", "--scale", "0"], "--scale must be between"),
    ("cli-scale-billions", None, ["--primitive", "monkey", "--scale", "100000"], "the limit is"),
    ("cli-sampling-unknown", None, ["--primitive", "monkey", "--sampling", "fancy"], "--sampling must be one of"),
    ("cli-mesh-unknown-format", lambda d: _off(f"{d}/m.xyz", "1 2 3\n"), ["--mesh", "MESH"], "xyz|format|importer"),
]


@pytest.mark.parametrize("row", CLI_ROWS, ids=[r[0] for r in CLI_ROWS])
def test_cli_bad_input(addon, tmp_path, row):
    name, write, args, fragment = row
    mesh = write(str(tmp_path)) if write else None
    sample = save_sample_png(str(tmp_path / "sample.png"))
    one = make_sample_image("one", pixels=np.full((1, 1, 3), 0.5, np.float32))
    one.filepath_raw, one.file_format = str(tmp_path / "one.png"), 'PNG'
    one.save()
    bpy.data.images.remove(one)
    with open(tmp_path / "text.png", "w") as f:
        f.write("not an image")
    names = {"MESH": mesh, "ONEPIXEL": str(tmp_path / "one.png"), "TEXT": str(tmp_path / "text.png")}
    args = [names.get(a, a) for a in args]
    if "--sample" not in args:
        args += ["--sample", sample]
    out = tmp_path / "out"
    done = run_cli([*args, "--out", str(out), "--levels", "2", "--max-size", "32", "--no-metrics"])
    assert done.returncode == 2, (name, done.returncode, done.stderr[-3000:])
    errors = [line for line in done.stderr.splitlines() if line.startswith("synthesize.py: error:")]
    assert len(errors) == 1 and re.search(fragment, errors[0]), done.stderr[-3000:]
    assert "Traceback" not in done.stderr + done.stdout
    assert not (out / "result.blend").exists()


def test_non_manifold_object_is_repaired_not_refused(addon, scene):
    """An icosphere with a fin on one of its edges (a non-manifold edge, as kit-bashed models have)
    textures without error; the repair is reported, the original is left as it was."""
    import bmesh

    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    bm = bmesh.new()
    bm.from_mesh(sphere.data)
    bm.edges.ensure_lookup_table()
    edge = bm.edges[0]
    a, b = edge.verts
    tip = bm.verts.new((a.co + b.co) * 0.7)
    bm.faces.new((a, b, tip))
    bm.to_mesh(sphere.data)
    bm.free()
    faces_on = {}
    for polygon in sphere.data.polygons:
        for key in polygon.edge_keys:
            faces_on[key] = faces_on.get(key, 0) + 1
    assert max(faces_on.values()) == 3
    before = mesh_fingerprint(sphere)
    settings = scene.surfsynth
    settings.sample_image = make_sample_image()
    for name, value in {**FAST, "levels": 2, "scale": 2.0}.items():
        setattr(settings, name, value)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    info = addon.operators.last_run["info"]
    assert any("non-manifold" in n for n in info["notes"]), info["notes"]
    assert mesh_fingerprint(sphere) == before

