#!/usr/bin/env python3
"""A small PBR material made from one colour photo, for the demo: base colour as given, height from
its softened luminance, a tangent-space normal map (OpenGL) from the height's slope, roughness
falling where the stone is bright. Written with surfsynth's own PNG writer (16-bit normal and
height), named the Poly Haven way so load_material finds it.

    PYTHONPATH=build/python /usr/bin/python3 scripts/make_demo_material.py SAMPLE.png OUT_DIR
"""
import os
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, os.environ.get("SURFSYNTH_PYTHONPATH", str(HERE.parent / "build" / "python")))
import surfsynth  # noqa: E402

BUMP = 6.0  # the height's slope per pixel in the normal map, for its full range: a rough stone


def soften(a):
    """A 3 x 3 binomial blur, wrapping at the borders."""
    for axis in (0, 1):
        a = (np.roll(a, 1, axis) + 2 * a + np.roll(a, -1, axis)) / 4
    return a


def main(sample, out):
    colour = surfsynth.read_image(sample).pixels[:, :, :3]
    luminance = colour @ np.array([0.2126, 0.7152, 0.0722])
    height = soften(luminance)
    height = (height - height.min()) / max(np.ptp(height), 1e-9)
    gy, gx = np.gradient(height * BUMP)  # rows run down: up the image is -gy
    normal = np.stack([-gx, gy, np.ones_like(gx)], axis=2)
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    os.makedirs(out, exist_ok=True)
    stem = os.path.join(out, "demo_stone_")
    surfsynth.write_png(stem + "diff.png", colour, 8)
    surfsynth.write_png(stem + "disp.png", height, 16)
    surfsynth.write_png(stem + "nor_gl.png", normal * 0.5 + 0.5, 16)
    surfsynth.write_png(stem + "rough.png", 0.85 - 0.45 * height, 8)
    print(f"make_demo_material: {out} (base colour, height, normal, roughness; {colour.shape[1]} x {colour.shape[0]})")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
