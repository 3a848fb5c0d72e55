"""Materials in Blender: a folder of maps or the object's own material as the sample, every map baked
to its PNG at its depth, a new material wired with them on the original, bad input reported with
nothing changed, and the CLI's --material."""
import json
import os

import bpy
import numpy as np
import pytest

from conftest import FAST, active, make_sample_pixels, mesh_fingerprint, run_cli

FAST_ARGS = ["--levels", "2", "--scale", "2.2", "--max-size", "32", "--render-size", "96", "--render-samples", "4"]


def write_maps(core, folder, size=32, names=None):
    """A small material under Poly Haven names: 8-bit colour and roughness, 16-bit normal and height."""
    os.makedirs(folder, exist_ok=True)
    colour = make_sample_pixels(size, 3)
    height = colour.mean(axis=2)
    gy, gx = np.gradient(height * 8.0)
    normal = np.stack([-gx, gy, np.ones_like(gx)], axis=2)
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    maps = {"diff": (colour, 8), "rough": (0.2 + 0.6 * height[:, :, None], 8), "metal": (height[:, :, None] > 0.5, 8),
            "nor_gl": (normal * 0.5 + 0.5, 16), "disp": (height[:, :, None], 16)}
    for key, (pixels, bits) in maps.items():
        if names is None or key in names:
            core.write_png(os.path.join(folder, f"stone_{key}_{size}.png"), np.asarray(pixels, np.float64), bits)
    return str(folder)


def upstream(socket, kind):
    """The nearest node of type `kind` upstream of `socket` (breadth first over every link)."""
    frontier = [link.from_node for link in socket.links]
    seen = set()
    while frontier:
        node = frontier.pop(0)
        if node.type == kind:
            return node
        if node.name in seen:
            continue
        seen.add(node.name)
        frontier.extend(link.from_node for s in node.inputs for link in s.links)
    return None


def check_wired(material, folder_of_files=None):
    """Base Color, Roughness and Metallic from image textures; Normal through a tangent-space Normal
    Map node; the height as displacement; colour spaces; the files."""
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')
    images = {}
    for name, socket in (("base_color", "Base Color"), ("roughness", "Roughness"), ("metallic", "Metallic")):
        texture = upstream(bsdf.inputs[socket], 'TEX_IMAGE')
        assert texture is not None, f"{socket} is not linked to an image"
        images[name] = texture.image
    normal_map = bsdf.inputs["Normal"].links[0].from_node  # directly: Normal <- Normal Map <- image
    assert normal_map.type == 'NORMAL_MAP' and normal_map.space == 'TANGENT'
    images["normal"] = upstream(normal_map.inputs["Color"], 'TEX_IMAGE').image
    output = next(n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL')  # with a normal map: displacement
    displacement = upstream(output.inputs["Displacement"], 'DISPLACEMENT')
    images["height"] = upstream(displacement.inputs["Height"], 'TEX_IMAGE').image
    assert images["base_color"].colorspace_settings.name == "sRGB"
    for name in ("roughness", "metallic", "normal", "height"):
        assert images[name].colorspace_settings.name == "Non-Color", name
    if folder_of_files is not None:
        for name, image in images.items():
            assert os.path.basename(bpy.path.abspath(image.filepath)) == f"baked_{name}.png", name
    return normal_map, images


def configure_material(scene, folder, tmp_path, **overrides):
    settings = scene.surfsynth
    settings.sample_kind = "MATERIAL_FOLDER"
    settings.material_folder = folder
    for name, value in {**FAST, "levels": 2, "scale": 2.0, "bake": True, "bake_size": 64, "bake_margin": 2,
                        "bake_directory": str(tmp_path / "baked") + os.sep, **overrides}.items():
        setattr(settings, name, value)
    return settings


def test_material_folder_bakes_every_map_and_wires_a_material(addon, scene, tmp_path):
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "stone")
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    configure_material(scene, folder, tmp_path)
    before = mesh_fingerprint(sphere, ignore_materials=True)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    run = addon.operators.last_run
    info, result = run["info"], run["result"]
    assert result.material is not None and set(result.material.maps) == {
        "base_color", "roughness", "metallic", "normal", "height"}
    assert mesh_fingerprint(sphere, ignore_uv="SurfSynthUV", ignore_materials=True) == before
    # One PNG per map at its depth: 16 bits for the normal and height maps.
    maps = info["baked_maps"]
    assert set(maps) == set(result.material.maps)
    for name, baked in maps.items():
        read = core.read_image(baked["path"])
        assert read.bit_depth == (16 if name in ("normal", "height") else 8), name
        assert read.pixels.shape == (64, 64, 3 if name in ("base_color", "normal") else 1)
    # The 16-bit height came through without an 8-bit step: most levels are not multiples of 257.
    levels = np.rint(core.read_image(maps["height"]["path"]).pixels * 65535).astype(np.int64)
    covered = levels > 0  # texels beyond the UV islands and the margin stay 0
    assert covered.mean() > 0.2 and np.mean(levels[covered] % 257 != 0) > 0.9
    normal_map, images = check_wired(sphere.data.materials[-1])
    uv_name = sphere.data.uv_layers.active.name
    assert normal_map.uv_map == uv_name
    # The result object keeps the base colour, as for an image sample.
    new = bpy.data.objects[sphere.name + ".surfsynth"]
    assert "surfsynth" in new.data.color_attributes
    # The normal PNG is the core's bake with the tangents Blender computes for the UV map.
    target = addon.mesh_reading.evaluated_triangles(sphere, bpy.context.evaluated_depsgraph_get(), uv_name,
                                              tangent_frames=True)
    assert target["tangents"] is not None
    expected = core.bake_material(result, target["vertices"], target["faces"], target["uvs"],
                                  target_tangents=target["tangents"], target_normals=target["normals"], size=64,
                                  margin=2)
    written = core.read_image(maps["normal"]["path"]).pixels
    assert np.abs(written - expected["normal"]).max() < 1.0 / 65535 + 1e-6


def test_object_material_is_the_sample(addon, scene, tmp_path):
    """The object's own material (image textures into its Principled BSDF, roughness through a
    Separate Color node, normal through a Normal Map node) becomes the sample; it stays as it was."""
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "stone")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
    sphere = active(bpy.context.active_object)
    material = bpy.data.materials.new("Stone")
    material.use_nodes = True
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')

    def texture(key, colorspace):
        node = tree.nodes.new("ShaderNodeTexImage")
        node.image = bpy.data.images.load(os.path.join(folder, f"stone_{key}_32.png"))
        node.image.colorspace_settings.name = colorspace
        return node

    tree.links.new(texture("diff", "sRGB").outputs["Color"], bsdf.inputs["Base Color"])
    separate = tree.nodes.new("ShaderNodeSeparateColor" if bpy.app.version >= (3, 3, 0) else "ShaderNodeSeparateRGB")
    tree.links.new(texture("rough", "Non-Color").outputs["Color"], separate.inputs[0])
    tree.links.new(separate.outputs[1], bsdf.inputs["Roughness"])
    normal_map = tree.nodes.new("ShaderNodeNormalMap")
    tree.links.new(texture("nor_gl", "Non-Color").outputs["Color"], normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])
    sphere.data.materials.append(material)
    links_before = len(tree.links)

    settings = configure_material(scene, "", tmp_path, bake=True)
    settings.sample_kind = "OBJECT_MATERIAL"
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    result = addon.operators.last_run["result"]
    assert set(result.material.maps) == {"base_color", "roughness", "normal"}
    assert result.material.bit_depths["normal"] == 16
    expected = core.read_image(os.path.join(folder, "stone_rough_32.png")).pixels
    np.testing.assert_array_equal(result.material.maps["roughness"], expected)
    assert [m.name for m in sphere.data.materials] == ["Stone", sphere.name + ".surfsynth.baked"]
    assert len(tree.links) == links_before
    # Again, with the baked material active: the sample is still the object's own material.
    sphere.active_material_index = 1
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert addon.operators.last_run["result"].material.name == "Stone"
    assert [m.name for m in sphere.data.materials] == ["Stone", sphere.name + ".surfsynth.baked"]


def test_folder_with_a_plain_normal_name_needs_its_convention(addon, scene, tmp_path):
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "plain", names={"diff", "nor_gl"})
    os.rename(os.path.join(folder, "stone_nor_gl_32.png"), os.path.join(folder, "stone_normal_32.png"))
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    active(bpy.context.active_object)
    settings = configure_material(scene, folder, tmp_path, bake=False)
    with pytest.raises(RuntimeError):
        bpy.ops.surfsynth.synthesize()
    assert "convention" in addon.operators.last_run["error"]
    settings.normal_convention = "DX"
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    assert addon.operators.last_run["result"].material.normal_convention == "dx"


def test_height_without_a_normal_map_goes_through_a_bump_node(addon, scene, tmp_path):
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "bumpy", names={"diff", "disp"})
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    configure_material(scene, folder, tmp_path)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    tree = sphere.data.materials[-1].node_tree
    bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')
    bump = bsdf.inputs["Normal"].links[0].from_node
    assert bump.type == 'BUMP'
    assert os.path.basename(bpy.path.abspath(upstream(bump.inputs["Height"], 'TEX_IMAGE').image.filepath)) \
        .endswith("_surfsynth_height.png")


def test_sample_width_sets_the_scale(addon, scene, tmp_path):
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "stone")
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = active(bpy.context.active_object)
    configure_material(scene, folder, tmp_path, bake=False, sample_width=0.8)
    assert bpy.ops.surfsynth.synthesize() == {'FINISHED'}
    result = addon.operators.last_run["result"]
    # The cube's diagonal is 2 sqrt 3; a sample 0.8 wide spans it 2 sqrt 3 / 0.8 times.
    assert result.stats["scale"] == pytest.approx(2 * 3 ** 0.5 / 0.8, rel=1e-6)  # a float32 property
    assert result.stats["sample_width"] == pytest.approx(0.8)
    del cube


@pytest.mark.parametrize("case,fragment", [
    ("no_base_colour", "no base colour"),
    ("not_aligned", "'roughness'.*do not align"),
    ("not_a_folder", "not a folder"),
])
def test_bad_material_is_reported_and_changes_nothing(addon, scene, tmp_path, case, fragment):
    import re

    core = addon.synthesis_job.core
    folder = tmp_path / "bad"
    if case == "no_base_colour":
        write_maps(core, folder, names={"rough", "nor_gl"})
    elif case == "not_aligned":
        write_maps(core, folder, names={"diff"})
        core.write_png(str(folder / "stone_rough_32.png"), np.zeros((32, 48)), 8)
    else:
        folder = tmp_path / "missing"
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)
    sphere = active(bpy.context.active_object)
    configure_material(scene, str(folder), tmp_path)
    before = mesh_fingerprint(sphere)
    objects, images = set(bpy.data.objects), set(bpy.data.images)
    with pytest.raises(RuntimeError):  # the operator's ERROR report
        bpy.ops.surfsynth.synthesize()
    error = addon.operators.last_run["error"]
    assert re.search(fragment, error), error
    assert mesh_fingerprint(sphere) == before
    assert set(bpy.data.objects) == objects and set(bpy.data.images) == images


def test_cli_material(addon, tmp_path):
    core = addon.synthesis_job.core
    folder = write_maps(core, tmp_path / "stone")
    out = tmp_path / "out"
    done = run_cli(["--primitive", "torus", "--material", folder, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    names = {"result.blend", "render.png", "report.json"} | {
        f"baked_{m}.png" for m in ("base_color", "roughness", "metallic", "normal", "height")}
    assert names <= set(os.listdir(out))
    with open(out / "report.json") as f:
        report = json.load(f)
    assert report["parameters"]["material"] == os.path.abspath(folder)
    maps = report["maps"]
    assert maps["normal"]["bit_depth"] == 16 and maps["height"]["bit_depth"] == 16
    assert maps["base_color"]["bit_depth"] == 8 and maps["base_color"]["channels"] == 3
    assert maps["roughness"]["size"] == [64, 64] and maps["roughness"]["input_bit_depth"] == 8
    for name, entry in maps.items():
        assert core.read_image(entry["file"]).bit_depth == entry["bit_depth"], name
    # result.blend: the torus' new material is wired to the PNGs.
    with bpy.data.libraries.load(str(out / "result.blend"), link=False) as (source, loaded):
        loaded.materials = [m for m in source.materials if m.endswith(".surfsynth.baked")]
    assert len(loaded.materials) == 1
    check_wired(loaded.materials[0], folder_of_files=str(out))
    bpy.data.materials.remove(loaded.materials[0])


def test_cli_bad_material_exits_2(addon, tmp_path):
    done = run_cli(["--primitive", "torus", "--material", str(tmp_path), "--out", str(tmp_path / "out"), *FAST_ARGS])
    assert done.returncode == 2 and "no base colour" in done.stderr, done.stderr[-500:]


def test_jpeg_and_exr_maps_are_read_by_blender(addon, scene, tmp_path):
    """Formats the core leaves to Blender (no Pillow in Blender 4.2's Python): a JPEG base colour is
    8-bit, a float EXR height keeps its float values (beyond [0, 1] too), both as stored."""
    folder = tmp_path / "formats"
    folder.mkdir()
    size = 32
    colour = make_sample_pixels(size, 5)
    height = (np.linspace(0, 3, size * size, dtype=np.float32).reshape(size, size))
    for name, pixels, kind in (("stone_diff_32.jpg", colour, 'JPEG'), ("stone_disp_32.exr", height, 'OPEN_EXR')):
        image = bpy.data.images.new(name, size, size, alpha=False, float_buffer=kind == 'OPEN_EXR')
        if kind == 'OPEN_EXR':  # before the pixels: changing it regenerates a generated image
            image.colorspace_settings.name = "Non-Color"
        rgba = np.ones((size, size, 4), np.float32)
        rgba[:, :, :3] = (pixels if pixels.ndim == 3 else pixels[:, :, None])[::-1]
        image.pixels.foreach_set(rgba.ravel())
        image.filepath_raw = str(folder / name)
        image.file_format = kind
        image.save()
        bpy.data.images.remove(image)
    images_before = set(bpy.data.images)
    material = addon.samples.read_material_folder(str(folder))
    assert set(bpy.data.images) == images_before  # the reads leave no datablocks behind
    assert material.bit_depths == {"base_color": 8, "height": 32}
    assert np.abs(material.maps["height"][:, :, 0] - height).max() < 1e-3  # half floats at most
    assert material.maps["height"].max() > 2.9
    # As stored, up to JPEG's loss (a colour transform would be off by about 0.2 on average).
    assert np.abs(material.maps["base_color"] - colour).mean() < 0.03
