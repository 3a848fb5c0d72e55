"""Fixtures for the Blender tests. They run in both runtimes: inside Debian's `blender` 3.4 (through
pytest_in_blender.py) and in a Python that has the `bpy` module of Blender 4.2 - 5.3 (python -m pytest, run_bpy.sh).

The run_*.sh scripts set SURFSYNTH_ADDON_KIND (legacy | extension), SURFSYNTH_ADDON_ZIP (the package
to install), SURFSYNTH_LEGACY_ZIP (the add-on the CLI uses) and point Blender's user folders at a
temporary directory so that nothing of the user's configuration is read or written."""
import hashlib
import os
import struct
import subprocess
import sys
import zlib

import bpy
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "scripts", "synthesize.py")
KIND = os.environ.get("SURFSYNTH_ADDON_KIND", "legacy")
ADDON_ZIP = os.environ.get("SURFSYNTH_ADDON_ZIP")
MODULE = "surfsynth" if KIND == "legacy" else "bl_ext.user_default.surfsynth"
# Meshes shipped with the repository (tests/data/SOURCES.md); the larger shared set is used as well when present.
DATA_MESHES = os.path.join(ROOT, "tests", "data", "meshes")
SHARED_MESHES = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "meshes"))


def mesh_cases(shipped, shared=()):
    """Paths of the shipped meshes named, then of those shared meshes named that are present."""
    paths = [os.path.join(DATA_MESHES, name) for name in shipped]
    return paths + [p for p in (os.path.join(SHARED_MESHES, name) for name in shared) if os.path.isfile(p)]

# Small and fast: a 32-pixel sample, 2-3 levels, a few thousand finest faces per run.
FAST = {"levels": 3, "scale": 1.5, "max_size": 32}


def _raise(exc):
    raise exc


def enable_addon():
    """Enables the installed add-on strictly: any exception in register() fails the caller."""
    import addon_utils

    module = addon_utils.enable(MODULE, default_set=True, handle_error=_raise)
    assert module is not None, f"{MODULE} did not enable"
    return module


def disable_addon():
    import addon_utils

    addon_utils.disable(MODULE, default_set=True, handle_error=_raise)


@pytest.fixture(scope="session")
def addon():
    assert ADDON_ZIP and os.path.isfile(ADDON_ZIP), "SURFSYNTH_ADDON_ZIP must name the packaged add-on"
    if KIND == "legacy":
        assert 'FINISHED' in bpy.ops.preferences.addon_install(filepath=ADDON_ZIP, overwrite=True)
    else:
        assert 'FINISHED' in bpy.ops.extensions.package_install_files(
            filepath=ADDON_ZIP, repo="user_default", enable_on_install=False)
    return enable_addon()


def _reset_settings(settings):
    for prop in settings.bl_rna.properties:
        if prop.identifier != "rna_type":
            settings.property_unset(prop.identifier)


@pytest.fixture
def scene(addon):
    """An empty scene with default SurfSynth settings, per test."""
    for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.images):
        for block in list(collection):
            if block.name not in ("Render Result", "Viewer Node"):
                collection.remove(block)
    bpy.context.view_layer.update()
    scene = bpy.context.scene
    _reset_settings(scene.surfsynth)
    return scene


def make_sample_pixels(size=32, seed=1):
    """A smooth, isotropic-looking colour field in [0.15, 0.85] (never black, so unfilled texels show)."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size] / size
    field = np.zeros((size, size, 3))
    for _ in range(6):
        f = rng.uniform(2, 6, size=2) * 2 * np.pi
        field += np.sin(f[0] * x + f[1] * y + rng.uniform(0, 6.3))[:, :, None] * rng.uniform(0.2, 1, 3)
    field = (field - field.min()) / (np.ptp(field) + 1e-9)
    return (0.15 + 0.7 * field).astype(np.float32)


def make_sample_image(name="sample", size=32, seed=1, pixels=None):
    pixels = make_sample_pixels(size, seed) if pixels is None else pixels
    h, w = pixels.shape[:2]
    image = bpy.data.images.new(name, w, h, alpha=False)
    rgba = np.ones((h, w, 4), dtype=np.float32)
    rgba[:, :, :3] = pixels[::-1]
    image.pixels.foreach_set(rgba.ravel())
    return image


def save_sample_png(path, size=32, seed=1):
    image = make_sample_image("sample_file", size, seed)
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def write_grey_png(path, size=32, seed=1):
    """A real 8-bit greyscale PNG (one channel in the file) of the smooth field, written by hand: the
    bpy module's Python has no PIL, and Blender itself saves RGB(A)."""
    grey = np.round(255 * make_sample_pixels(size, seed).mean(axis=2)).astype(np.uint8)
    raw = b"".join(b"\0" + row.tobytes() for row in grey)  # filter type 0 per row

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", size, size, 8, 0, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    return path


def write_obj(path, vertices, faces):
    with open(path, "w") as f:
        f.writelines(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in vertices)
        f.writelines("f " + " ".join(str(i + 1) for i in face) + "\n" for face in faces)
    return path


def open_tube(segments=24, rings=6):
    """An open cylinder (two boundary loops) as quads."""
    angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    vertices = [(np.cos(a), np.sin(a), z) for z in np.linspace(-1, 1, rings) for a in angles]
    faces = [(r * segments + s, r * segments + (s + 1) % segments, (r + 1) * segments + (s + 1) % segments,
              (r + 1) * segments + s) for r in range(rings - 1) for s in range(segments)]
    return vertices, faces


def active(obj):
    bpy.context.view_layer.update()
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj
    bpy.context.view_layer.update()  # matrix_world follows location/rotation/scale only after an update
    return obj


def mesh_fingerprint(obj, ignore_uv=None, ignore_materials=False):
    """A hash of the mesh's geometry, attributes, UV maps and materials (and the object's transform)."""
    mesh = obj.data
    digest = hashlib.sha256()

    def add(tag, items, prop, size, dtype):
        values = np.empty(len(items) * size, dtype=dtype)
        items.foreach_get(prop, values)
        digest.update(tag.encode())
        digest.update(values.tobytes())

    add("co", mesh.vertices, "co", 3, np.float32)
    add("edges", mesh.edges, "vertices", 2, np.int32)
    add("loops", mesh.loops, "vertex_index", 1, np.int32)
    add("loop_start", mesh.polygons, "loop_start", 1, np.int32)
    add("material_index", mesh.polygons, "material_index", 1, np.int32)
    for attribute in sorted(mesh.attributes, key=lambda a: a.name):
        if attribute.name == ignore_uv:
            continue
        prop = {"FLOAT": "value", "INT": "value", "BOOLEAN": "value", "INT8": "value",
                "FLOAT_VECTOR": "vector", "FLOAT2": "vector", "FLOAT_COLOR": "color", "BYTE_COLOR": "color",
                "STRING": None, "INT32_2D": "value", "QUATERNION": "value"}.get(attribute.data_type)
        digest.update(f"{attribute.name}:{attribute.domain}:{attribute.data_type}".encode())
        if prop is not None and len(attribute.data):
            first = getattr(attribute.data[0], prop)
            size = len(first) if hasattr(first, "__len__") else 1
            dtype = bool if attribute.data_type == "BOOLEAN" else np.float32 if "FLOAT" in attribute.data_type \
                or "COLOR" in attribute.data_type else np.int32
            add(attribute.name, attribute.data, prop, size, dtype)
    for layer in mesh.uv_layers:
        if layer.name != ignore_uv:
            add("uv:" + layer.name, layer.data, "uv", 2, np.float32)
    if not ignore_materials:
        digest.update(repr([m.name if m else None for m in mesh.materials]).encode())
    digest.update(np.array(obj.matrix_world, dtype=np.float64).tobytes())
    return digest.hexdigest()


def run_cli(args, timeout=300, addon_zip=None):
    """Runs scripts/synthesize.py the way this runtime runs scripts: blender -b --python ... -- ARGS
    (Blender 3.4) or python synthesize.py ARGS (the bpy module), with the legacy zip unless given."""
    addon_zip = addon_zip or os.environ.get("SURFSYNTH_LEGACY_ZIP")
    extra = ["--addon", addon_zip] if addon_zip else []
    if bpy.app.binary_path and os.path.basename(bpy.app.binary_path).startswith("blender"):
        command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                   "--python", CLI, "--", *args, *extra]
    else:
        command = [sys.executable, CLI, *args, *extra]
    env = dict(os.environ, PATH="/usr/bin:/bin")
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)
