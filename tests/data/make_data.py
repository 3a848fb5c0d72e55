"""Writes tests/data/: the small test data the suites use on a bare clone (see SOURCES.md).

    python3 tests/data/make_data.py [SHARED_DATA]      # SHARED_DATA: the folder with meshes/, textures/, materials/

The procedural meshes (bumpy_disk.off, finned_disk.off, holey_sphere.obj) are made here from formulas and need
nothing. The shipped third-party files are made from the SHARED_DATA copies (their licences are in SOURCES.md):
meshes stripped of texture coordinates and normals with coordinates rounded to 6 decimals, images halved
(Lanczos) or, for the material sets, reduced to 128 x 128. Running it again writes the same files."""
from __future__ import annotations

import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent


def write_off(path, v, f):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(v)} {len(f)} 0\n")
        out.writelines(f"{a:.5f} {b:.5f} {c:.5f}\n" for a, b, c in v)
        out.writelines(f"3 {a} {b} {c}\n" for a, b, c in f)


def write_obj(path, v, f, header):
    with open(path, "w") as out:
        out.write(f"# {header}\n")
        out.writelines(f"v {a:.6f} {b:.6f} {c:.6f}\n" for a, b, c in v)
        out.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f)


def grid_faces(nx, ny):
    """Two triangles per cell of an nx x ny vertex grid (row-major, x fastest), ccw seen from +z."""
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="xy")
    a = (j * nx + i).ravel()
    b, c, d = a + 1, a + nx + 1, a + nx
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def bumpy_disk(n=40):
    """A smooth open surface with one boundary loop (disk topology, genus 0): a dome with gentle bumps over
    a round domain, standing in for camelhead's open surface. Polar grid (rings x sectors) around a centre."""
    rings, sectors = n // 2, 2 * n
    v = [(0.0, 0.0, 0.0)]
    for r in range(1, rings + 1):
        rho = r / rings
        for s in range(sectors):
            t = 2 * np.pi * (s + 0.5 * (r % 2)) / sectors
            v.append((rho * np.cos(t), rho * np.sin(t), 0.0))
    v = np.array(v)
    x, y = v[:, 0], v[:, 1]
    v[:, 2] = 0.45 * (1 - x * x - y * y) + 0.06 * np.sin(3 * x + 1) * np.cos(2 * y)
    f = []
    ring = lambda r, s: 1 + (r - 1) * sectors + s % sectors  # noqa: E731
    for s in range(sectors):
        f.append((0, ring(1, s), ring(1, s + 1)))
    for r in range(1, rings):
        odd = r % 2  # ring r is turned by half a sector when r is odd
        for s in range(sectors):
            a, b = ring(r, s), ring(r, s + 1)
            c, d = ring(r + 1, s + odd), ring(r + 1, s + 1 + odd)
            f += [(a, c, d), (a, d, b)] if odd else [(a, c, b), (b, c, d)]
    return v, np.array(f)


def finned_disk():
    """An open height field (one boundary loop) with a thin fin across it: a sheet about 0.3% of the
    bounding diagonal thick at its foot and 0.15 tall, on a gently curved square. Stands in for camelhead's
    thin fin, which remeshing used to erode (the regression test's case)."""
    w, height = 0.004, 0.15  # half width of the fin's foot, its height; the square is [-1, 1]^2
    outer = np.concatenate([np.linspace(-1, -0.12, 23), np.linspace(-0.12, -2 * w, 6)[1:]])
    slope = np.linspace(-w, 0, 7)  # fin flank, 6 rows up to the crest
    xs = np.concatenate([outer, [-1.5 * w], slope, -slope[::-1][1:], [1.5 * w], -outer[::-1]])
    ys = np.linspace(-1, 1, 61)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    envelope = np.clip(1 - (Y / 0.6) ** 2, 0, None) ** 0.5
    fin = height * envelope * np.clip(1 - np.abs(X) / w, 0, None)
    Z = 0.2 * (1 - 0.5 * X * X - 0.5 * Y * Y) + fin
    v = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    return v, grid_faces(len(xs), len(ys))


def holey_sphere():
    """A closed bumpy sphere with five small holes whose vertices stay in the file unreferenced: genus 0,
    five boundary loops, like the Stanford bunny scan (holes in its base, 1113 unreferenced vertices)."""
    sys.path.insert(0, str(HERE.parents[1] / "scripts"))
    from surface_fixtures import sphere

    v, f = sphere(4)
    v = np.asarray(v, float)
    f = np.asarray(f)
    x, y, z = v.T
    v = v * (1 + 0.08 * np.sin(3 * x + 0.5) * np.cos(2 * y - 0.3) + 0.05 * np.sin(4 * z))[:, None]
    v[:, 2] *= 1.3
    centres = np.array([[0, 0, -1], [0.6, 0.2, -0.8], [-0.5, 0.5, -0.7], [0.1, -0.7, -0.7], [0.9, 0, 0.3]], float)
    centres /= np.linalg.norm(centres, axis=1)[:, None]
    unit = np.asarray(sphere(4)[0], float)
    mid = unit[f].mean(axis=1)
    mid /= np.linalg.norm(mid, axis=1)[:, None]
    keep = np.ones(len(f), bool)
    for c, radius in zip(centres, [0.24, 0.17, 0.2, 0.15, 0.19]):
        keep &= np.linalg.norm(mid - c, axis=1) > radius
    return v, f[keep]


def strip_mesh(src, dst, header):
    sys.path.insert(0, str(HERE.parents[1] / "scripts"))
    from meshio_lite import read_mesh

    v, f = read_mesh(src)
    write_obj(dst, v, f, header)


def halve(src, dst):
    from PIL import Image

    im = Image.open(src).convert("RGB")
    im.resize((im.width // 2, im.height // 2), Image.LANCZOS).save(dst, optimize=True)


def shrink_jpeg(src, dst, size=128):
    from PIL import Image

    im = Image.open(src)
    im.resize((size, size), Image.LANCZOS).save(dst, quality=92)


def main():
    meshes, textures, materials = HERE / "meshes", HERE / "textures", HERE / "materials"
    for d in (meshes, textures, materials / "rock058", materials / "metal053c"):
        d.mkdir(parents=True, exist_ok=True)
    write_off(meshes / "bumpy_disk.off", *bumpy_disk())
    write_off(meshes / "finned_disk.off", *finned_disk())
    write_obj(meshes / "holey_sphere.obj", *holey_sphere(), "procedural (tests/data/make_data.py): genus 0, "
              "five holes, their vertices unreferenced")
    if len(sys.argv) < 2:
        return
    shared = pathlib.Path(sys.argv[1])
    strip_mesh(shared / "meshes/spot_triangulated.obj", meshes / "spot.obj",
               "Spot by Keenan Crane, public domain (SOURCES.md); texture coordinates dropped")
    strip_mesh(shared / "meshes/bob_tri.obj", meshes / "bob.obj",
               "Bob by Keenan Crane, CC0 1.0 (SOURCES.md); texture coordinates and normals dropped")
    for name in ("rust", "brick", "gravel"):
        halve(shared / f"textures/{name}.png", textures / f"{name}.png")
    from PIL import Image

    Image.open(shared / "textures/scales_161.png").convert("RGB").save(textures / "scales_161.png", optimize=True)
    for folder in ("rock058", "metal053c"):
        for src in sorted((shared / "materials" / folder).glob("*.jpg")):
            shrink_jpeg(src, materials / folder / src.name.replace("512", "128"))


if __name__ == "__main__":
    main()
