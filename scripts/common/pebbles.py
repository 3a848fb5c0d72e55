"""A procedural PBR material, the stand-in of the material scripts when no data folder is given."""
import numpy as np


def procedural_material(size=128, seed=5):
    """Pebbles: height is a sum of soft bumps, colour and roughness follow it, normals from its slope."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size].astype(float)
    height = np.zeros((size, size))
    for _ in range(60):
        cx, cy, r = rng.uniform(0, size), rng.uniform(0, size), rng.uniform(4, 12)
        dx = np.minimum(np.abs(x - cx), size - np.abs(x - cx))
        dy = np.minimum(np.abs(y - cy), size - np.abs(y - cy))
        height = np.maximum(height, np.clip(1 - (dx ** 2 + dy ** 2) / r ** 2, 0, None) ** 0.5)
    gy, gx = np.gradient(height * 6)
    normal = np.stack([-gx, gy, np.ones_like(gx)], axis=2)
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    colour = np.stack([0.3 + 0.4 * height, 0.28 + 0.3 * height, 0.25 + 0.2 * height], axis=2)
    colour += 0.04 * rng.standard_normal(colour.shape)
    return {"base_color": np.clip(colour, 0, 1).astype(np.float32), "height": height.astype(np.float32),
            "roughness": (0.9 - 0.5 * height).astype(np.float32), "normal_gl": (normal * 0.5 + 0.5).astype(np.float32)}
