"""Writes the seed corpora of the fuzz harnesses (tests/fuzz/corpus/{mesh,image}) in the byte layout
that fuzz_bytes.hpp decodes: small valid inputs for the fuzzer to mutate. Run once; the files are
committed. python3 tests/fuzz/make_seeds.py"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def u16(n):
    return struct.pack("<H", n)


def coord(x):  # a lattice value (b - 128) / 32
    return bytes([0, int(round(x * 32)) + 128])


def mesh(vertices, faces, flags=0, seed=0):
    out = u16(len(vertices)) + u16(len(faces)) + bytes([flags])
    for p in vertices:
        out += b"".join(coord(c) for c in p)
    for f in faces:
        out += bytes(f)
    return out + bytes([seed])


def image(h, w, c, levels, max_size_index, upsample, values):
    out = u16(h) + u16(w) + u16(c) + u16(levels) + bytes([max_size_index, upsample, 255])
    return out + b"".join(bytes([0, v]) for v in values)


OCTA_V = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
OCTA_F = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
TETRA_V = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
TETRA_F = [(0, 1, 2), (0, 3, 1), (0, 2, 3), (1, 3, 2)]
# a 3 x 3 grid of vertices: a square disk of 8 triangles
GRID_V = [(x, y, 0) for y in (-1, 0, 1) for x in (-1, 0, 1)]
GRID_F = [f for j in range(2) for i in range(2)
          for f in [(3 * j + i, 3 * j + i + 1, 3 * j + i + 4), (3 * j + i, 3 * j + i + 4, 3 * j + i + 3)]]
# an open tube: 6 around, 3 rings (two boundary loops)
TUBE_V = [(c, s, z) for z in (-1, 0, 1) for c, s in [(1, 0), (0.5, 0.875), (-0.5, 0.875), (-1, 0), (-0.5, -0.875),
                                                     (0.5, -0.875)]]
TUBE_F = [f for r in range(2) for i in range(6)
          for f in [(6 * r + i, 6 * r + (i + 1) % 6, 6 * (r + 1) + (i + 1) % 6),
                    (6 * r + i, 6 * (r + 1) + (i + 1) % 6, 6 * (r + 1) + i)]]

MESHES = {
    "octahedron": mesh(OCTA_V, OCTA_F, flags=4),
    "octahedron-off": mesh(OCTA_V, OCTA_F, flags=0x40 | 10),
    "tetrahedron": mesh(TETRA_V, TETRA_F, flags=2, seed=3),
    "triangle": mesh(TETRA_V[:3], [(0, 1, 2)], flags=1),
    "grid": mesh(GRID_V, GRID_F, flags=0x80 | 6),
    "tube": mesh(TUBE_V, TUBE_F, flags=12),
    "two-components": mesh(OCTA_V + [(x / 4 + 1.5, y / 4, z / 4) for x, y, z in TETRA_V],
                           OCTA_F + [tuple(i + 6 for i in f) for f in TETRA_F], flags=8),
}
IMAGES = {
    "rgb-16-levels-2": image(16, 16, 3, 2, 3, 0, [(i * 37) % 256 for i in range(16 * 16 * 3)]),
    "grey-24-levels-3": image(24, 24, 1, 3, 0, 1, [(i * 11) % 256 for i in range(24 * 24)]),
    "rgba-12x40-levels-1": image(12, 40, 4, 1, 2, 0, [(i * 5) % 256 for i in range(12 * 40 * 4)]),
    "greyalpha-32-levels-4": image(32, 32, 2, 4, 5, 1, [(i * 3) % 256 for i in range(32 * 32 * 2)]),
}

for folder, items in (("mesh", MESHES), ("image", IMAGES)):
    os.makedirs(os.path.join(HERE, "corpus", folder), exist_ok=True)
    for name, data in items.items():
        with open(os.path.join(HERE, "corpus", folder, name), "wb") as f:
            f.write(data)
