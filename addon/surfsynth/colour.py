"""Colour encodings. Samples are sRGB-encoded and synthesis copies their stored values (docs/design.md
"Baking"); Blender's FLOAT_COLOR attributes hold scene-linear values, so a result is decoded once;
baked PNGs stay sRGB.
"""
import numpy as np


def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((np.maximum(c, 0.0) + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c):
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.maximum(c, 0.0) ** (1.0 / 2.4) - 0.055).astype(np.float32)
