"""Small PIL helpers shared by the picture scripts: faces painted flat, panels with captions."""
from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

CAPTION = 16


def to_bytes(values):
    return np.clip(np.rint(np.asarray(values, np.float64) * 255), 0, 255).astype(np.uint8)


def draw_plane(vertices, faces, colours, extent, size):
    """Paints flat faces of the plane z = 0 (points (x, y) in [0, extent]^2, y up) into a size x size
    image; super-sampled twice so that faces about one pixel large are drawn without gaps."""
    big = 2 * size
    img = Image.new("RGB", (big, big), (40, 40, 40))
    draw = ImageDraw.Draw(img)
    xy = np.asarray(vertices)[:, :2] * (big / extent)
    xy[:, 1] = big - xy[:, 1]
    for face, c in zip(np.asarray(faces), to_bytes(colours)):
        draw.polygon([tuple(xy[v]) for v in face], fill=tuple(int(x) for x in c))
    return img.resize((size, size), Image.BOX)


def captioned(img, text):
    out = Image.new("RGB", (img.width, img.height + CAPTION), (255, 255, 255))
    out.paste(img, (0, CAPTION))
    ImageDraw.Draw(out).text((4, 2), text, fill=(0, 0, 0))
    return out


def side_by_side(panels, gap=6):
    width = sum(p.width for p in panels) + gap * (len(panels) - 1)
    height = max(p.height for p in panels)
    out = Image.new("RGB", (width, height), (255, 255, 255))
    x = 0
    for p in panels:
        out.paste(p, (x, 0))
        x += p.width + gap
    return out


def stacked(rows, gap=6):
    width = max(r.width for r in rows)
    height = sum(r.height for r in rows) + gap * (len(rows) - 1)
    out = Image.new("RGB", (width, height), (255, 255, 255))
    y = 0
    for r in rows:
        out.paste(r, (0, y))
        y += r.height + gap
    return out
