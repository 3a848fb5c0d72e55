"""Materials: loading map sets, matching on base colour + height, baking every map through the same
coordinates (scalar maps, 16-bit precision), and bad material input."""
import math
import os

import numpy as np
import pytest

from conftest import MATERIALS, SHARED_DATA

from surface_fixtures import flat_square  # noqa: E402

import surfsynth  # noqa: E402
from surfsynth import image_io  # noqa: E402
from surfsynth.material import appearance  # noqa: E402

SHARED_MATERIALS = SHARED_DATA / "materials"


def textured(size=64, seed=3):
    """A small sample with structure at a few scales (smoothed noise), values in [0, 1]."""
    rng = np.random.default_rng(seed)
    noise = rng.random((size, size))
    f = np.fft.fft2(noise)
    k = np.fft.fftfreq(size)[:, None] ** 2 + np.fft.fftfreq(size)[None, :] ** 2
    field = np.real(np.fft.ifft2(f * np.exp(-k * 400.0)))
    field = (field - field.min()) / np.ptp(field)
    return field


def colour_of(field, seed=4):
    rng = np.random.default_rng(seed)
    rgb = np.stack([field, 0.6 * field + 0.2, 0.3 + 0.4 * field ** 2], axis=2)
    return np.clip(rgb + 0.05 * rng.standard_normal(rgb.shape), 0, 1).astype(np.float32)


def write_set(folder, names, size=32, bits=8):
    """Writes synthetic maps under the given file names (name -> kind); returns the paths."""
    os.makedirs(folder, exist_ok=True)
    field = textured(size)
    paths = {}
    for name, kind in names.items():
        if kind in ("color", "normal", "arm"):
            pixels = colour_of(field)
        else:
            pixels = field[:, :, None]
        path = os.path.join(folder, name)
        image_io.write_png(path, pixels, bits)
        paths[kind] = path
    return paths


# --- loading -----------------------------------------------------------------------------------------------

def test_ambientcg_names(tmp_path):
    write_set(tmp_path, {"Rock1_1K-PNG_Color.png": "color", "Rock1_1K-PNG_Roughness.png": "r",
                         "Rock1_1K-PNG_NormalGL.png": "normal", "Rock1_1K-PNG_NormalDX.png": "normal",
                         "Rock1_1K-PNG_Displacement.png": "h", "Rock1_1K-PNG_Metalness.png": "m",
                         "Rock1_1K-PNG_AmbientOcclusion.png": "ao", "Rock1.png": "preview"})
    m = surfsynth.load_material(tmp_path)
    assert list(m.maps) == ["base_color", "roughness", "metallic", "normal", "height", "ao"]
    assert m.normal_convention == "gl"
    assert any("NormalDX" in n for n in m.notes) and any("Rock1.png" in n for n in m.notes)
    assert m.maps["base_color"].shape == (32, 32, 3) and m.maps["roughness"].shape == (32, 32, 1)


def test_poly_haven_names_and_packed_arm(tmp_path):
    write_set(tmp_path, {"rusty_metal_02_diff_1k.png": "color", "rusty_metal_02_nor_dx_1k.png": "normal",
                         "rusty_metal_02_arm_1k.png": "arm", "rusty_metal_02_disp_1k.png": "h"})
    m = surfsynth.load_material(tmp_path)
    # "metal" in the asset's name is not a metalness map: the key found last decides.
    assert set(m.maps) == {"base_color", "normal", "height", "ao", "roughness", "metallic"}
    arm = image_io.read_image(tmp_path / "rusty_metal_02_arm_1k.png").pixels
    np.testing.assert_array_equal(m.maps["ao"][:, :, 0], arm[:, :, 0])
    np.testing.assert_array_equal(m.maps["roughness"][:, :, 0], arm[:, :, 1])
    np.testing.assert_array_equal(m.maps["metallic"][:, :, 0], arm[:, :, 2])
    # DirectX normals arrive in OpenGL's convention (green flipped).
    dx = image_io.read_image(tmp_path / "rusty_metal_02_nor_dx_1k.png").pixels
    np.testing.assert_allclose(m.maps["normal"][:, :, 1], 1.0 - dx[:, :, 1], atol=1e-7)
    assert m.normal_convention == "dx"


def test_mapping_keeps_bit_depth_resamples_and_takes_extra_maps():
    field = textured(64)
    base16 = np.rint(colour_of(field) * 65535).astype(np.uint16)
    rough_small = np.rint(textured(32) * 255).astype(np.uint8)
    m = surfsynth.load_material({"base_color": base16, "roughness": rough_small, "wetness": field.astype(np.float32)})
    assert m.bit_depths == {"base_color": 16, "roughness": 8, "wetness": 32}
    assert m.sizes["roughness"] == (32, 32) and m.maps["roughness"].shape == (64, 64, 1)
    assert any("roughness resampled" in n for n in m.notes)
    np.testing.assert_array_equal(m.maps["base_color"], base16.astype(np.float32) / 65535)
    assert "wetness" in m.maps and m.maps["wetness"].shape == (64, 64, 1)


MATERIAL_SETS = [("rock058", {"base_color", "roughness", "normal", "height", "ao"}),  # ambientCG names
                 ("metal053c", {"base_color", "roughness", "metallic", "normal", "height"})]  # Poly Haven names


@pytest.mark.parametrize("root,side", [(MATERIALS, 128)] + ([(SHARED_MATERIALS, 512)] if SHARED_MATERIALS.is_dir() else []),
                         ids=lambda x: str(x) if isinstance(x, int) else x.parent.name)
@pytest.mark.parametrize("folder,maps", MATERIAL_SETS)
def test_material_folders_load(root, side, folder, maps):
    m = surfsynth.load_material(os.path.join(root, folder))
    assert set(m.maps) == maps and m.size == (side, side) and m.normal_convention == "gl"
    assert all(m.maps[k].shape[:2] == (side, side) for k in maps)


def test_exr_maps_read_as_float(tmp_path):
    oiio = pytest.importorskip("OpenImageIO")
    values = (textured(32) * 3.0).astype(np.float32)  # float data beyond [0, 1] stays as it is
    path = str(tmp_path / "stone_disp.exr")
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(32, 32, 1, oiio.FLOAT))
    out.write_image(values[:, :, None])  # (H, W, C): OpenImageIO misreads a 2-D array
    out.close()
    m = surfsynth.load_material({"base_color": colour_of(textured(32)), "height": path})
    assert m.bit_depths["height"] == 32
    np.testing.assert_array_equal(m.maps["height"][:, :, 0], values)


# --- bad material input --------------------------------------------------------------------------------------

def test_bad_material_input_names_the_map(tmp_path):
    base = colour_of(textured(32))
    with pytest.raises(ValueError, match="no base colour"):
        surfsynth.load_material({"roughness": base[:, :, 0]})
    broken = tmp_path / "broken_rough.png"
    broken.write_bytes(image_io.PNG_SIGNATURE + b"\0\0\0\x0dIHDR" + b"\0" * 5)
    with pytest.raises(ValueError, match="'roughness'"):
        surfsynth.load_material({"base_color": base, "roughness": str(broken)})
    with pytest.raises(ValueError, match="'roughness'.*no such file"):
        surfsynth.load_material({"base_color": base, "roughness": str(tmp_path / "missing.png")})
    with pytest.raises(ValueError, match="'height'.*do not align"):
        surfsynth.load_material({"base_color": base, "height": np.zeros((32, 48), np.float32)})
    with pytest.raises(ValueError, match="'normal'.*convention"):
        surfsynth.load_material({"base_color": base, "normal": base})
    with pytest.raises(ValueError, match="'normal'.*convention"):
        surfsynth.load_material({"base_color": base, "normal": base}, normal_convention="y-up")
    with pytest.raises(ValueError, match="two base_color maps"):
        write_set(tmp_path / "twice", {"a_diff.png": "color", "a_Color.png": "color"})
        surfsynth.load_material(tmp_path / "twice")
    with pytest.raises(ValueError, match="not a folder"):
        surfsynth.load_material(tmp_path / "nowhere")


# --- synthesis and bake --------------------------------------------------------------------------------------

def synthetic_material(size=64, roughness=None):
    field = textured(size)
    base = colour_of(field)
    maps = {"base_color": base, "height": field.astype(np.float32)}
    if roughness is not None:
        maps["roughness"] = roughness(base).astype(np.float32)
    return surfsynth.load_material(maps)


def plane_run(material, **options):
    vertices, faces, uvs = flat_square()
    result = surfsynth.synthesize(vertices, faces, material, levels=3, seed=2, scale=2 * math.sqrt(2), **options)
    return result, vertices, faces, uvs


def test_appearance_keeps_colours_and_adds_height():
    material = synthetic_material()
    space = appearance(material, 1.0)
    assert space is not None and 0 <= space.dropped < 0.05
    projected = space.project(material).reshape(-1, 3)
    np.testing.assert_allclose(space.colours(projected), material.base_color.reshape(-1, 3), atol=0.05)
    assert appearance(material, 0.0) is None  # weight 0: base colour alone, as an image


def test_roughness_that_is_a_function_of_colour_keeps_it_in_every_texel():
    linear = lambda rgb: 0.25 + 0.5 * rgb[:, :, :1]
    result, vertices, faces, uvs = plane_run(synthetic_material(roughness=linear))
    assert result.material is not None and result.appearance is not None
    baked = surfsynth.bake_material(result, vertices, faces, uvs, size=128, margin=0)
    assert set(baked) == {"base_color", "height", "roughness"}
    assert baked["base_color"].shape == (128, 128, 3) and baked["roughness"].shape == (128, 128, 1)
    # Linear in colour: every read (nearest, bilinear, clamped bicubic) and every blend keeps it.
    np.testing.assert_allclose(baked["roughness"], linear(baked["base_color"]), atol=2e-6)
    # Any function survives whole-pixel reads with hard cuts.
    curve = lambda rgb: np.sqrt(rgb[:, :, 1:2]) * rgb[:, :, 2:3]
    result, vertices, faces, uvs = plane_run(synthetic_material(roughness=curve))
    baked = surfsynth.bake_material(result, vertices, faces, uvs, size=128, margin=0, filter="nearest", seam_band=0)
    np.testing.assert_allclose(baked["roughness"], curve(baked["base_color"]), atol=2e-6)


def test_sixteen_bit_maps_stay_sixteen_bit_to_the_png(tmp_path):
    rng = np.random.default_rng(5)
    field = textured(64)
    # Height levels that 8 bits cannot hold: none is a multiple of 257 (65535 / 255).
    levels = np.rint(field * 60000 + 1000).astype(np.uint16)
    levels[levels % 257 == 0] += 1
    path = str(tmp_path / "h16.png")
    image_io.write_png(path, levels[:, :, None] / 65535.0, 16)
    material = surfsynth.load_material({"base_color": colour_of(field), "height": path})
    assert material.bit_depths["height"] == 16
    result, vertices, faces, uvs = plane_run(material, max_size=64)
    baked = surfsynth.bake_material(result, vertices, faces, uvs, size=128, margin=0, filter="nearest", seam_band=0)
    stored = baked["height"][:, :, 0] * 65535.0
    assert np.abs(stored - np.rint(stored)).max() < 0.02  # whole 16-bit levels of the input
    assert set(np.unique(np.rint(stored).astype(np.uint16))) <= set(np.unique(levels))
    assert np.count_nonzero(np.rint(stored).astype(np.int64) % 257) > 0.99 * stored.size
    out = str(tmp_path / "baked_height.png")
    image_io.write_png(out, baked["height"], 16)
    back = image_io.read_image(out)
    assert back.bit_depth == 16
    np.testing.assert_array_equal(np.rint(back.pixels[:, :, 0] * 65535), np.rint(stored))
    del rng


def test_image_results_refuse_bake_material():
    vertices, faces, uvs = flat_square()
    result = surfsynth.synthesize(vertices, faces, colour_of(textured(64)), levels=3, seed=1)
    with pytest.raises(ValueError, match="not a material"):
        surfsynth.bake_material(result, vertices, faces, uvs, size=32)
    with pytest.raises(ValueError, match="height_weight needs a material"):
        surfsynth.synthesize(vertices, faces, colour_of(textured(64)), levels=3, height_weight=1.0)


def test_same_seed_same_material_bake():
    material = synthetic_material(roughness=lambda rgb: rgb[:, :, :1])
    a, vertices, faces, uvs = plane_run(material)
    b, *_ = plane_run(material)
    baked_a = surfsynth.bake_material(a, vertices, faces, uvs, size=64)
    baked_b = surfsynth.bake_material(b, vertices, faces, uvs, size=64)
    for name in baked_a:
        np.testing.assert_array_equal(baked_a[name], baked_b[name])


def test_sample_width_sets_the_texel_density():
    vertices, faces, _ = flat_square()
    image = colour_of(textured(64))
    # The unit square's diagonal is sqrt(2): a sample 0.5 units wide is 2 sqrt(2) copies across it.
    by_width = surfsynth.synthesize(vertices, faces, image, levels=3, seed=1, sample_width=0.5)
    by_scale = surfsynth.synthesize(vertices, faces, image, levels=3, seed=1, scale=2 * math.sqrt(2))
    assert by_width.stats["base_faces"] == by_scale.stats["base_faces"]
    assert by_width.stats["scale"] == pytest.approx(2 * math.sqrt(2))
    with pytest.raises(ValueError, match="one of sample_width"):
        surfsynth.synthesize(vertices, faces, image, levels=3, sample_width=0.5, scale=2)
    with pytest.raises(ValueError, match="positive length"):
        surfsynth.synthesize(vertices, faces, image, levels=3, sample_width=-1)
