"""Normal maps through the bake: a height field whose slope is known everywhere (cones: the surface
rises at 30 degrees away from scattered centres), its normal map made from it, synthesized on a plane
whose UV map is turned 90 degrees and on a sphere. The baked normal, decoded in the target's tangent
frame, must tilt by the known angle, downhill of the baked height map: both maps went through the same
copies, so the height map tells where each texel's slope points."""
import math

import numpy as np
import pytest


from surface_fixtures import flat_square, uv_sphere  # noqa: E402

import surfsynth  # noqa: E402

TILT = math.radians(30.0)
SAMPLE = 128


def cone_material(convention="gl"):
    """Height = distance to the nearest of jittered centres (slope 1 pixel per pixel, normalised to
    [0, 1]); its normal map tilts by TILT away from the centres, in `convention`; base colour follows
    the height (so the search sees the structure) with a little noise."""
    rng = np.random.default_rng(11)
    step = 16
    grid = np.arange(step // 2, SAMPLE + step, step, dtype=float)
    centres = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2) + rng.uniform(-5, 5, (grid.size ** 2, 2))
    y, x = np.mgrid[0:SAMPLE, 0:SAMPLE] + 0.5
    d = np.sqrt((x[..., None] - centres[:, 0]) ** 2 + (y[..., None] - centres[:, 1]) ** 2)
    nearest = d.argmin(axis=2)
    distance = d.min(axis=2)
    gx = (x - centres[nearest, 0]) / np.maximum(distance, 1e-9)  # unit gradient, image x right
    gy = (y - centres[nearest, 1]) / np.maximum(distance, 1e-9)  # image y down
    # Downhill in (right, up) coordinates: -(gx, -gy).
    normal = np.stack([-math.sin(TILT) * gx, math.sin(TILT) * gy, np.full_like(gx, math.cos(TILT))], axis=2)
    if convention == "dx":
        normal[:, :, 1] *= -1
    height = distance / distance.max()
    base = np.stack([height, 0.5 * height + 0.25, 1 - height], axis=2)
    base = np.clip(base + 0.03 * rng.standard_normal(base.shape), 0, 1)
    return surfsynth.load_material({"base_color": base.astype(np.float32), "height": height.astype(np.float32),
                                    f"normal_{convention}": (normal * 0.5 + 0.5).astype(np.float32)})


def decoded(baked):
    n = baked["normal"].astype(np.float64) * 2.0 - 1.0
    return n / np.linalg.norm(n, axis=2, keepdims=True)  # as the renderer reads it


def angles_to_expected(n, slope_t, slope_b, mask):
    """Degrees between the decoded normals n and the normals that tilt by TILT down the given
    tangent-space slope directions, over the masked texels."""
    length = np.maximum(np.hypot(slope_t, slope_b), 1e-12)  # flat texels are outside every mask
    expected = np.stack([-math.sin(TILT) * slope_t / length, -math.sin(TILT) * slope_b / length,
                         np.full(slope_t.shape, math.cos(TILT))], axis=2)
    cos = np.clip(np.einsum("ijk,ijk->ij", n, expected), -1, 1)
    return np.degrees(np.arccos(cos))[mask]


def smooth_slope_mask(height, border=4):
    """Texels where the baked height is locally a plane (forward and backward differences agree
    within 25%): away from cone tips, ridges between cones, seams between copies and the border."""
    h = height.astype(np.float64)
    forward_x, backward_x = h[1:-1, 2:] - h[1:-1, 1:-1], h[1:-1, 1:-1] - h[1:-1, :-2]
    forward_y, backward_y = h[2:, 1:-1] - h[1:-1, 1:-1], h[1:-1, 1:-1] - h[:-2, 1:-1]
    scale = np.hypot(forward_x + backward_x, forward_y + backward_y) / 2
    typical = np.median(scale)
    ok = (np.abs(forward_x - backward_x) < 0.25 * typical) & (np.abs(forward_y - backward_y) < 0.25 * typical)
    ok &= scale > 0.5 * typical
    mask = np.zeros(h.shape, bool)
    mask[1:-1, 1:-1] = ok
    mask[:border], mask[-border:], mask[:, :border], mask[:, -border:] = False, False, False, False
    return mask


def texel_gradients(height):
    """Central differences of the baked height per texel: (d/du, d/dv) in UV units."""
    n = height.shape[0]
    d_col = np.gradient(height.astype(np.float64), axis=1) * n
    d_row = np.gradient(height.astype(np.float64), axis=0) * n
    return d_col, -d_row  # rows run down, v up


@pytest.fixture(scope="module")
def plane_result():
    vertices, faces, uvs = flat_square()
    result = surfsynth.synthesize(vertices, faces, cone_material(), levels=3, seed=3, scale=2 * math.sqrt(2))
    # The UV map turned 90 degrees: u along +y, v along -x.
    turned = np.stack([uvs[:, :, 1], 1.0 - uvs[:, :, 0]], axis=2).astype(np.float32)
    return result, vertices, faces, turned


def test_plane_with_turned_uvs_matches_the_known_slope(plane_result):
    result, vertices, faces, uvs = plane_result
    # MikkTSpace's frame for this map: tangent dP/du = +y, bitangent dP/dv = -x = +1 * (z x y).
    tangents = np.zeros((len(faces), 3, 4), np.float32)
    tangents[:, :, 1] = 1.0
    tangents[:, :, 3] = 1.0
    normals = np.zeros((len(faces), 3, 3), np.float32)
    normals[:, :, 2] = 1.0
    baked = surfsynth.bake_material(result, vertices, faces, uvs, target_tangents=tangents, target_normals=normals,
                                    size=256, margin=0)
    n = decoded(baked)
    du, dv = texel_gradients(baked["height"][:, :, 0])
    mask = smooth_slope_mask(baked["height"][:, :, 0])
    assert mask.mean() > 0.1
    errors = angles_to_expected(n, du, dv, mask)
    assert np.median(errors) < 2.0 and np.mean(errors < 5.0) > 0.8, (np.median(errors), np.mean(errors < 5.0))
    # Without tangents the frame comes from the UV derivatives and the vertex normals: the same here.
    fallback = surfsynth.bake_material(result, vertices, faces, uvs, size=256, margin=0)
    np.testing.assert_allclose(fallback["normal"], baked["normal"], atol=1e-5)


def test_gl_and_dx_inputs_bake_to_the_same_normals(plane_result):
    _, vertices, faces, uvs = plane_result
    baked = []
    for convention in ("gl", "dx"):
        result = surfsynth.synthesize(vertices, faces, cone_material(convention), levels=3, seed=3,
                                      scale=2 * math.sqrt(2))
        baked.append(surfsynth.bake_material(result, vertices, faces, uvs, size=128, margin=0)["normal"])
    np.testing.assert_allclose(baked[0], baked[1], atol=1e-6)


def test_sphere_matches_the_known_slope():
    columns, rows = 64, 32
    vertices, faces, uvs = uv_sphere(columns, rows)
    # About one sample pixel per texel at the equator of a 512 bake: the sample spans pi / 2.
    result = surfsynth.synthesize(vertices, faces, cone_material(), levels=3, seed=5,
                                  scale=2 * math.sqrt(3) / (math.pi / 2))
    longitude = 2 * np.pi * uvs[:, :, 0].astype(np.float64)
    tangents = np.stack([-np.sin(longitude), np.cos(longitude), np.zeros_like(longitude),
                         np.ones_like(longitude)], axis=2).astype(np.float32)
    normals = (vertices[faces] / np.linalg.norm(vertices[faces], axis=2, keepdims=True)).astype(np.float32)
    size = 512
    baked = surfsynth.bake_material(result, vertices, faces, uvs, target_tangents=tangents, target_normals=normals,
                                    size=size, margin=2)
    height = baked["height"][:, :, 0]
    du, dv = texel_gradients(height)
    latitude = np.pi * (1 - (np.arange(size) + 0.5) / size) - np.pi / 2  # per row
    # Slopes along the unit tangent and bitangent: |dP/du| = 2 pi cos(latitude), |dP/dv| = pi.
    slope_t = du / (2 * np.pi * np.cos(latitude))[:, None]
    slope_b = dv / np.pi
    mask = smooth_slope_mask(height) & (np.abs(latitude) < math.radians(50))[:, None]
    assert mask.mean() > 0.05
    errors = angles_to_expected(decoded(baked), slope_t, slope_b, mask)
    assert np.median(errors) < 2.5 and np.mean(errors < 5.0) > 0.85, (np.median(errors), np.mean(errors < 5.0))
