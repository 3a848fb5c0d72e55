"""SURFSYNTH_OT_synthesize on real Blender objects: the result object, its colour attribute, the
untouched original, the bake, re-running, and errors as reports."""
import os

import bpy
import numpy as np
import pytest
from mathutils.bvhtree import BVHTree

from conftest import (FAST, active, make_sample_image, make_sample_pixels, mesh_cases, mesh_fingerprint,
                      open_tube, save_sample_png, write_grey_png)


def configure(scene, image, **overrides):
    settings = scene.surfsynth
    settings.sample_image = image
    for name, value in {**FAST, **overrides}.items():
        setattr(settings, name, value)
    return settings


def world_vertices(obj):
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float64)
    obj.data.vertices.foreach_get("co", co)
    m = np.array(obj.matrix_world)
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def check_result(addon, original, fingerprint):
    run = addon.operators.last_run
    assert "error" not in run, run.get("error")
    result = run["result"]
    new = bpy.data.objects[original.name + ".surfsynth"]
    assert new.users_collection == original.users_collection
    assert np.allclose(np.array(new.matrix_world), np.array(original.matrix_world), atol=1e-6)
    mesh = new.data
    assert len(mesh.polygons) == len(result.faces)
    attribute = mesh.color_attributes["surfsynth"]
    assert attribute.domain == 'CORNER' and attribute.data_type == 'FLOAT_COLOR'
    assert len(attribute.data) == 3 * len(result.faces) == len(mesh.loops)
    colors = np.empty(len(attribute.data) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", colors)
    corners = colors.reshape(-1, 3, 4)
    assert np.all(corners == corners[:, :1]), "the three corners of a face must carry the same colour"
    srgb = addon.colour.linear_to_srgb(corners[:, 0, :3])
    assert np.abs(srgb - result.face_colors).max() < 1e-4
    assert np.abs(world_vertices(new) - result.vertices).max() < 1e-4 * max(1.0, np.ptp(result.vertices))
    material = mesh.materials[0]
    nodes = [n for n in material.node_tree.nodes if n.type == 'VERTEX_COLOR']
    assert nodes and nodes[0].layer_name == "surfsynth" and nodes[0].outputs["Color"].is_linked
    if fingerprint is not None:
        assert mesh_fingerprint(original) == fingerprint, "the original object changed"
    return new, result


def test_suzanne(addon, scene):
    bpy.ops.mesh.primitive_monkey_add(size=2.0, location=(1.0, -2.0, 0.5), rotation=(0.3, 0.0, 0.7))
    suzanne = bpy.context.active_object
    suzanne.scale = (1.0, 1.5, 0.8)  # world scale is taken into account
    active(suzanne)
    configure(scene, make_sample_image())
    before = mesh_fingerprint(suzanne)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    new, result = check_result(addon, suzanne, before)
    assert bpy.context.view_layer.objects.active == new
    assert result.stats["finest_faces"] == len(result.faces)


def test_mirrored_open_mesh_keeps_winding(addon, scene):
    """A tube with two boundary loops under a mirroring transform: normals of the result point the
    same way as the original's."""
    vertices, faces = open_tube()
    mesh = bpy.data.meshes.new("Tube")
    mesh.from_pydata(vertices, [], faces)
    tube = bpy.data.objects.new("Tube", mesh)
    scene.collection.objects.link(tube)
    tube.scale = (-1.0, 1.0, 1.0)
    active(tube)
    configure(scene, make_sample_image(), levels=2, scale=2.0)
    before = mesh_fingerprint(tube)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    new, _ = check_result(addon, tube, before)
    # Outward normals: the centre of each face points away from the tube's axis.
    m = np.array(new.matrix_world)[:3, :3]
    normals = np.empty(len(new.data.polygons) * 3)
    new.data.polygons.foreach_get("normal", normals)
    centres = np.empty(len(new.data.polygons) * 3)
    new.data.polygons.foreach_get("center", centres)
    world_normals = normals.reshape(-1, 3) @ np.linalg.inv(m)
    radial = centres.reshape(-1, 3) @ m.T
    radial[:, 2] = 0
    assert np.mean(np.sum(world_normals * radial, axis=1) > 0) > 0.95


def test_split_seam_is_closed(addon, scene):
    """A tube whose seam column is duplicated (as UV seams and PLY files split meshes) is synthesized
    as the tube it is: two boundary loops, not a strip with one."""
    segments, rings = 16, 5
    angles = [*np.linspace(0, 2 * np.pi, segments, endpoint=False), 0.0]  # the last column repeats the first
    vertices = [(np.cos(a), np.sin(a), z) for z in np.linspace(-1, 1, rings) for a in angles]
    faces = [(r * (segments + 1) + s, r * (segments + 1) + s + 1, (r + 1) * (segments + 1) + s + 1,
              (r + 1) * (segments + 1) + s) for r in range(rings - 1) for s in range(segments)]
    mesh = bpy.data.meshes.new("SplitTube")
    mesh.from_pydata(vertices, [], faces)
    tube = bpy.data.objects.new("SplitTube", mesh)
    scene.collection.objects.link(tube)
    active(tube)
    configure(scene, make_sample_image(), levels=2, scale=2.0)
    before = mesh_fingerprint(tube)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    _, result = check_result(addon, tube, before)
    assert result.stats["remesh"]["boundary_loops_in"] == 2
    assert "closed split seams: merged 5 vertices" in addon.operators.last_run["info"]["notes"]


def test_lost_detail_is_reported(addon, scene):
    """A needle far thinner than the base's edges is smoothed over: the run finishes, and the core's
    note saying where (and what keeps it) reaches the run's info, next to the synthesis warnings."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
    sphere = bpy.context.active_object
    top = max(sphere.data.vertices, key=lambda v: v.co.z)
    top.co = (0.0, 0.0, 3.0)
    active(sphere)
    configure(scene, make_sample_image(), levels=2, scale=2.0)
    before = mesh_fingerprint(sphere)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    _, result = check_result(addon, sphere, before)
    info = addon.operators.last_run["info"]
    lost = [n for n in info["notes"] if n.startswith("lost detail")]
    assert len(lost) == 1 and "more base faces keep it" in lost[0], info["notes"]
    assert result.stats["remesh"]["hausdorff_at"][2] > 2.0  # near the tip
    assert info["warnings"] == result.stats["warnings"]


def _inside_mask(uvs, size):
    """Texels whose centre lies in a UV triangle (row 0 = top, like the core's image), and for each
    such texel its triangle and barycentric coordinates."""
    owner = np.full((size, size), -1, dtype=np.int64)
    bary = np.zeros((size, size, 3))
    for t, tri in enumerate(uvs * size):
        lo = np.floor(tri.min(axis=0)).astype(int)
        hi = np.ceil(tri.max(axis=0)).astype(int)
        xs, ys = np.meshgrid(np.arange(max(lo[0], 0), min(hi[0] + 1, size)),
                             np.arange(max(lo[1], 0), min(hi[1] + 1, size)))
        p = np.stack([xs.ravel() + 0.5, ys.ravel() + 0.5], axis=1)
        a, b, c = tri
        d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1])
        if abs(d) < 1e-12:
            continue
        l0 = ((b[1] - c[1]) * (p[:, 0] - c[0]) + (c[0] - b[0]) * (p[:, 1] - c[1])) / d
        l1 = ((c[1] - a[1]) * (p[:, 0] - c[0]) + (a[0] - c[0]) * (p[:, 1] - c[1])) / d
        l2 = 1 - l0 - l1
        inside = (l0 > 1e-6) & (l1 > 1e-6) & (l2 > 1e-6)
        rows = size - 1 - p[inside, 1].astype(int)
        cols = p[inside, 0].astype(int)
        owner[rows, cols] = t
        bary[rows, cols] = np.stack([l0[inside], l1[inside], l2[inside]], axis=1)
    return owner, bary


def _dilate(mask, rings):
    out = mask.copy()
    for _ in range(rings):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def _saved_png(path, size):
    """The saved PNG as (size, size, 4) float, row 0 = top (like the core's image)."""
    saved = bpy.data.images.load(path)
    pixels = np.empty(size * size * 4, dtype=np.float32)
    saved.pixels.foreach_get(pixels)
    bpy.data.images.remove(saved)
    return pixels.reshape(size, size, 4)[::-1]


def test_bake_on_mesh_without_uv_map(addon, scene, tmp_path):
    """Bake Mode Face Colours: each texel takes the flat colour of the closest synthesized face."""
    bpy.ops.mesh.primitive_cylinder_add(vertices=24, end_fill_type='NOTHING', calc_uvs=False)
    cylinder = active(bpy.context.active_object)
    assert len(cylinder.data.uv_layers) == 0
    size, margin = 128, 4
    configure(scene, make_sample_image(), levels=2, scale=2.0, bake=True, bake_mode="faces", bake_size=size,
              bake_margin=margin, bake_directory=str(tmp_path) + os.sep)
    before = mesh_fingerprint(cylinder, ignore_materials=True)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    new, result = check_result(addon, cylinder, None)
    info = addon.operators.last_run["info"]

    # The only changes to the original: one UV map (Smart UV Project) and one material slot.
    assert info["added_uv_map"] == "SurfSynthUV" and cylinder.data.uv_layers.keys() == ["SurfSynthUV"]
    assert mesh_fingerprint(cylinder, ignore_uv="SurfSynthUV", ignore_materials=True) == before
    assert [m.name for m in cylinder.data.materials] == [cylinder.name + ".surfsynth.baked"]

    # The saved PNG is the bake, in sRGB, wired through the UV map.
    path = info["baked_path"]
    assert os.path.isfile(path) and path.startswith(str(tmp_path))
    material = cylinder.data.materials[0]
    texture = next(n for n in material.node_tree.nodes if n.type == 'TEX_IMAGE')
    uv_node = next(n for n in material.node_tree.nodes if n.type == 'UVMAP')
    assert texture.image.colorspace_settings.name == "sRGB" and uv_node.uv_map == "SurfSynthUV"
    assert texture.inputs["Vector"].is_linked and texture.outputs["Color"].is_linked
    png = _saved_png(path, size)[:, :, :3]

    # Every texel inside a UV island, and the margin around the islands, is filled.
    vertices, faces, uvs = addon.mesh_reading.mesh_triangles(cylinder, bpy.context.evaluated_depsgraph_get(),
                                                       "SurfSynthUV")
    owner, bary = _inside_mask(uvs, size)
    inside = owner >= 0
    assert inside.mean() > 0.2
    baked = addon.operators.last_run["baked"]
    assert np.all(np.asarray(baked.filled)[inside])
    filled_png = png.max(axis=2) > 0.5 / 255
    assert np.all(filled_png[inside])
    assert np.all(filled_png[_dilate(inside, margin - 1)]), "the margin around the islands is not filled"

    # Baked colours are those of the closest synthesized face at sample texels.
    tree = BVHTree.FromPolygons(result.vertices.tolist(), result.faces.tolist())
    rows, cols = np.nonzero(inside)
    pick = np.random.default_rng(0).choice(len(rows), size=min(300, len(rows)), replace=False)
    matches = 0
    for r, c in zip(rows[pick], cols[pick]):
        point = bary[r, c] @ vertices[faces[owner[r, c]]]
        _, _, index, _ = tree.find_nearest(point)
        matches += np.abs(png[r, c] - result.face_colors[index]).max() < 1.5 / 255
    assert matches >= 0.97 * len(pick), f"{matches} of {len(pick)} sample texels match"


def _bake_target(addon, obj):
    uv_name = obj.data.uv_layers.active.name
    return addon.mesh_reading.mesh_triangles(obj, bpy.context.evaluated_depsgraph_get(), uv_name)


def test_default_bake_reads_the_sample_pixels(addon, scene, tmp_path):
    """The default Bake Mode is Sample Pixels: the PNG is the core's sample-mode bake of the result
    (rows, sRGB and 8 bits aside), which differs from the flat face colours."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
    sphere = active(bpy.context.active_object)
    size = 96
    settings = configure(scene, make_sample_image(), levels=2, scale=2.0, bake=True, bake_size=size, bake_margin=2,
                         bake_directory=str(tmp_path) + os.sep)
    assert settings.bake_mode == "sample"
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    _, result = check_result(addon, sphere, None)
    run = addon.operators.last_run
    assert run["options"]["bake_mode"] == "sample" and run["baked"].stats["mode"] == "sample"
    png = _saved_png(run["info"]["baked_path"], size)
    assert np.all(png[:, :, 3] == 1.0)  # an RGB sample: the PNG has no transparency

    core = addon.synthesis_job.core
    vertices, faces, uvs = _bake_target(addon, sphere)
    expected = core.bake_texture(result, vertices, faces, uvs, size=size, margin=2, mode="sample")
    assert np.abs(png[:, :, :3] - np.clip(expected.image, 0, 1)).max() < 1.0 / 255
    flat = core.bake_texture(result, vertices, faces, uvs, size=size, margin=2, mode="faces")
    inside = np.asarray(expected.filled)
    differ = np.abs(np.asarray(expected.image) - np.asarray(flat.image)).max(axis=2)[inside] > 2.0 / 255
    assert differ.mean() > 0.2, "the sample-mode bake looks like the flat face colours"
    sample = make_sample_pixels()
    assert png[inside][:, :3].min() >= sample.min() - 2.0 / 255 and png[inside][:, :3].max() <= sample.max() + 2.0 / 255


def test_exact_search_runs_and_bakes(addon, scene, tmp_path):
    """Search Exact (fast): the run gets the search, and the bake (sample mode) still works."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    configure(scene, make_sample_image(), levels=2, scale=2.0, search="fast", bake=True, bake_size=64, bake_margin=2,
              bake_directory=str(tmp_path) + os.sep)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    _, result = check_result(addon, sphere, None)
    run = addon.operators.last_run
    assert run["options"]["search"] == "fast" and result.stats["search"] == "fast"
    assert 0.0 <= result.stats["coherence"] <= 1.0
    assert run["baked"].stats["mode"] == "sample" and run["baked"].stats["texels_inside"] > 0
    assert os.path.isfile(run["info"]["baked_path"])


def test_grey_sample_bakes_grey(addon, scene, tmp_path):
    """A greyscale PNG (one channel in the file) as the sample: the result and the sample-mode bake are grey."""
    path = write_grey_png(str(tmp_path / "grey.png"))
    image = bpy.data.images.load(path)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    size = 64
    configure(scene, image, levels=2, scale=2.0, bake=True, bake_size=size, bake_margin=2,
              bake_directory=str(tmp_path / "baked") + os.sep)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    _, result = check_result(addon, sphere, None)
    colours = np.asarray(result.face_colors)
    assert np.abs(colours - colours[:, :1]).max() < 1e-6
    run = addon.operators.last_run
    png = _saved_png(run["info"]["baked_path"], size)
    inside = np.asarray(run["baked"].filled)
    assert inside.mean() > 0.1
    assert np.abs(png[:, :, :3] - png[:, :, :1]).max() < 1.0 / 255, "the baked grey sample is not grey"
    grey = make_sample_pixels().mean(axis=2)
    assert png[inside][:, 0].min() >= grey.min() - 2.0 / 255 and png[inside][:, 0].max() <= grey.max() + 2.0 / 255


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_baked_image_of_any_channel_count(addon, scene, tmp_path, channels):
    """write_baked_image takes the core's 1-4 channels: grey is repeated into RGB; grey + alpha and
    RGBA keep their alpha (an RGBA PNG); without alpha the PNG is opaque."""
    from types import SimpleNamespace

    bpy.ops.mesh.primitive_plane_add()
    plane = active(bpy.context.active_object)
    size = 16
    rng = np.random.default_rng(channels)
    texels = np.round(rng.random((size, size, channels)) * 255) / 255
    texels[0, 0] = 0.0  # an empty texel, as outside the islands
    image = addon.scene_results.write_baked_image(plane, SimpleNamespace(image=texels.astype(np.float32)),
                                           str(tmp_path) + os.sep)
    assert tuple(image.size) == (size, size)
    png = _saved_png(bpy.path.abspath(image.filepath_raw), size)
    colour = np.repeat(texels[:, :, :1], 3, axis=2) if channels <= 2 else texels[:, :, :3]
    alpha = texels[:, :, -1] if channels in (2, 4) else np.ones((size, size))
    assert np.abs(png[:, :, :3] - colour).max() < 0.5 / 255
    assert np.abs(png[:, :, 3] - alpha).max() < 0.5 / 255
    with pytest.raises(ValueError, match="1..4"):
        addon.scene_results.baked_rgba(np.zeros((4, 4, 5), dtype=np.float32))


def test_running_again_replaces_the_result(addon, scene, tmp_path):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    configure(scene, make_sample_image(), levels=2, scale=2.0, bake=True, bake_size=64, bake_margin=2,
              bake_directory=str(tmp_path) + os.sep)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    counts = [len(c) for c in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.images)]
    uv_maps = sphere.data.uv_layers.keys()
    # The result is now active: Synthesize again works on its original and replaces it.
    scene.surfsynth.seed = 7
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert [len(c) for c in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.images)] == counts
    assert sphere.data.uv_layers.keys() == uv_maps
    assert [m.name for m in sphere.data.materials] == [sphere.name + ".surfsynth.baked"]
    assert addon.operators.last_run["options"]["seed"] == 7
    assert "Icosphere.surfsynth.surfsynth" not in bpy.data.objects


def test_flat_colour_sample_renders_as_its_colour(addon, scene, tmp_path):
    """Colour management: an sRGB sample colour becomes the same colour in the attribute (linear
    storage) and in the baked PNG (sRGB storage)."""
    colour = np.array([0.8, 0.4, 0.1], dtype=np.float32)
    image = make_sample_image("flat", pixels=np.tile(colour, (32, 32, 1)))
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    active(bpy.context.active_object)
    configure(scene, image, levels=2, scale=1.0, bake=True, bake_size=32, bake_margin=1,
              bake_directory=str(tmp_path) + os.sep)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    info = addon.operators.last_run["info"]
    attribute = bpy.data.objects[info["object"]].data.color_attributes["surfsynth"]
    value = np.array(attribute.data[0].color[:3])
    expected_linear = np.where(colour <= 0.04045, colour / 12.92, ((colour + 0.055) / 1.055) ** 2.4)
    assert np.abs(value - expected_linear).max() < 2e-3
    assert np.abs(np.array(attribute.data[0].color_srgb[:3]) - colour).max() < 2e-3
    saved = bpy.data.images.load(info["baked_path"])
    pixels = np.empty(len(saved.pixels), dtype=np.float32)
    saved.pixels.foreach_get(pixels)
    rgb = pixels.reshape(-1, 4)[:, :3]
    filled = rgb[rgb.max(axis=1) > 0]
    assert len(filled) > 0.3 * len(rgb)
    assert np.abs(filled - np.round(colour * 255) / 255).max() < 1.5 / 255


def test_errors_are_reports_and_change_nothing(addon, scene):
    bpy.ops.mesh.primitive_monkey_add()
    suzanne = active(bpy.context.active_object)
    before = mesh_fingerprint(suzanne)
    objects = set(bpy.data.objects)
    # poll() explains a missing sample
    assert not bpy.ops.surfsynth.synthesize.poll()
    # a sample too small for the levels: an ERROR report (RuntimeError for scripts), not a traceback
    configure(scene, make_sample_image(size=8), levels=4)
    with pytest.raises(RuntimeError, match="SurfSynth: .*(too small|at least)"):
        bpy.ops.surfsynth.synthesize()
    assert addon.operators.last_run["error_kind"] == "input"
    assert set(bpy.data.objects) == objects and mesh_fingerprint(suzanne) == before
    # not a mesh
    bpy.ops.object.light_add()
    assert not bpy.ops.surfsynth.synthesize.poll()


def test_sample_from_a_file_path_adds_no_image(addon, scene, tmp_path):
    path = save_sample_png(str(tmp_path / "sample.png"))
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    active(bpy.context.active_object)
    configure(scene, None, levels=2, scale=1.5)
    scene.surfsynth.sample_path = path
    images = set(bpy.data.images)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert set(bpy.data.images) == images
    assert addon.operators.last_run["result"].stats["sample_size"] == 32


def test_progress_fraction_grows_with_the_levels(addon):
    fraction = addon.operators.phase_fraction
    stage = addon.synthesis_job.Stage
    steps = [(stage("remesh"), 0, 1), (stage("analysis"), 1, 1), (stage("expand", 0, 3), 0, 1),
             (stage("sampling", 0, 3), 5, 10), (stage("sampling", 1, 3), 10, 10), (stage("sampling", 2, 3), 1, 10),
             (stage("sampling", 2, 3), 10, 10)]
    values = [fraction(*s) for s in steps]
    assert values == sorted(values) and values[0] == 0.0 and abs(values[-1] - 1.0) < 1e-9
    assert str(steps[3][0]) == "level 0/2: sampling" and steps[3][0].level == 0 and steps[3][0].levels == 3


def test_progress_reaches_the_add_on_as_structured_stages(addon):
    """The core's own callbacks carry the level as numbers: no text is parsed on the way."""
    core = addon.synthesis_job.core
    seen = []
    core.synthesize_plane(make_sample_pixels(), size=24, levels=3, max_size=32, search="coherent",
                          progress=lambda s, d, t: seen.append((s.name, s.level, s.levels)) or True)
    assert ("analysis", None, None) in seen
    # (no "expand" stages here: the coherent search's framed levels start from their copies, without
    # the surface's inverse step; tests/python/test_synthesis.py sees them with the exact search)
    assert {(n, k) for n, k, _ in seen if k is not None} >= {("sampling", 0), ("sampling", 1), ("sampling", 2)}
    assert {levels for _, k, levels in seen if k is not None} == {3}


def _read_off(path):
    with open(path) as f:
        words = f.read().split()
    nv, nf = int(words[1]), int(words[2])
    vertices = np.array(words[4:4 + 3 * nv], dtype=np.float64).reshape(nv, 3)
    rest = np.array(words[4 + 3 * nv:], dtype=np.int64)[:4 * nf].reshape(nf, 4)
    assert np.all(rest[:, 0] == 3), "triangles only"
    return vertices, rest[:, 1:]


# A boundary loop; closed, genus 1 (shipped), and the shared meshes they stand in for when present.
@pytest.mark.parametrize("path", mesh_cases(["bumpy_disk.off", "bob.obj"], shared=["camelhead.off", "bob_tri.obj"]),
                         ids=os.path.basename)
def test_mesh_from_data(addon, scene, path):
    name = os.path.basename(path)
    if name.endswith(".off"):
        vertices, faces = _read_off(path)
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(vertices.tolist(), [], faces.tolist())
        obj = bpy.data.objects.new(name, mesh)
        scene.collection.objects.link(obj)
    else:
        before_objects = set(bpy.data.objects)
        bpy.ops.wm.obj_import(filepath=path)
        obj = next(o for o in bpy.data.objects if o not in before_objects)
    active(obj)
    configure(scene, make_sample_image(), levels=2, scale=2.0)
    before = mesh_fingerprint(obj)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    check_result(addon, obj, before)


def test_estimate_forecasts_the_face_count(addon, scene):
    bpy.ops.mesh.primitive_monkey_add(size=2.0)
    suzanne = active(bpy.context.active_object)
    settings = configure(scene, make_sample_image())
    forecast = addon.synthesis_job.estimate(suzanne, settings, tuple(settings.sample_image.size))
    assert forecast["seconds"] > 0 and forecast["megabytes"] > 0 and forecast["sample_size"] == 32
    settings.search = "fast"  # the forecast is made again for another search
    exact = addon.synthesis_job.estimate(suzanne, settings, tuple(settings.sample_image.size))
    assert exact is not forecast and exact["sample_size"] == 32 and exact["finest_faces"] == forecast["finest_faces"]
    settings.search = "coherent"
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    finest = len(addon.operators.last_run["result"].faces)
    assert abs(forecast["finest_faces"] - finest) <= 0.2 * finest, (forecast, finest)
