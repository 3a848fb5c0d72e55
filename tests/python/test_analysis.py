"""The analysis pyramid through the Python binding (§4.1-4.7)."""
import numpy as np
import pytest

import surfsynth
from conftest import data_textures


def load(path):
    from PIL import Image

    return np.asarray(Image.open(path))


def test_version_and_face_counts(rng):
    pyr = surfsynth.analysis_pyramid(rng.random((128, 128, 3)), levels=4)
    assert isinstance(surfsynth.__version__, str)
    assert len(pyr.grids) == 2
    for g in pyr.grids:
        assert g.face_counts == [416, 1664, 6656, 26624]
        assert g.laplacian[0] is None
        for k, n in enumerate(g.face_counts):
            assert g.gaussian[k].shape == (n, 3) and g.gaussian[k].dtype == np.float32
            if k:
                assert g.laplacian[k].shape == (n, 3)
    assert pyr.notes == []


@pytest.mark.parametrize("upsample", ["paper", "centre"])
def test_reconstruction_on_real_samples(upsample):
    paths = data_textures()
    assert len(paths) >= 4, "tests/data/textures is part of the repository"
    for path in paths:
        pyr = surfsynth.analysis_pyramid(load(path), levels=4, upsample=upsample)
        for g in pyr.grids:
            err = np.abs(g.reconstruct() - g.gaussian[-1]).max()
            assert err < 1e-5, (path.name, err)


@pytest.mark.parametrize("upsample", ["paper", "centre"])
def test_constant_image(upsample):
    pyr = surfsynth.analysis_pyramid(np.full((64, 64, 3), 0.4, np.float32), levels=4, upsample=upsample)
    for g in pyr.grids:
        for k in range(4):
            assert np.allclose(g.gaussian[k], 0.4, atol=1e-6)
            if k:
                assert np.abs(g.laplacian[k]).max() < 1e-6


def test_structure_invariants_and_colours(rng):
    pyr = surfsynth.analysis_pyramid(rng.random((64, 64)), levels=4)
    h = pyr.hierarchy
    assert h.check() == []
    for k in range(h.levels):
        colours = h.parity(k)
        faces = h.faces(k)
        assert colours is not None and colours.shape == (len(faces),)
        tw = h.native.twins(k)
        f, e = np.nonzero(tw >= 0)
        assert np.all(colours[f] != colours[tw[f, e] // 3]), "colours alternate across interior edges"
        if k + 1 < h.levels:
            ch = h.children(k)
            assert np.array_equal(np.sort(ch.ravel()), np.arange(4 * len(faces)))
            assert np.array_equal(h.parents(k + 1)[ch[:, 0]], np.arange(len(faces)))
            # The centre child shares the parent's centroid on the flat grid.
            assert np.allclose(h.centroids(k + 1)[ch[:, 0]], h.centroids(k), atol=1e-9)


def test_neighbourhoods_and_eligibility(rng):
    pyr = surfsynth.analysis_pyramid(rng.random((128, 128, 3)), levels=4)
    g = pyr.grids[0]
    counts = [int(g.eligible(k).sum()) for k in range(4)]
    assert counts == [216, 1040, 5336, 23912]
    n0, n3 = g.neighbourhoods(0), g.neighbourhoods(3)
    assert n0.shape == (416, 12) and n3.shape == (26624, 36)
    inner = n3[g.eligible(3)]
    assert (inner >= 0).all()
    assert all(len(set(row)) == 36 for row in inner[:500])


def test_notes_say_what_was_done():
    rgba = np.zeros((70, 100, 4), np.uint8)
    pyr = surfsynth.analysis_pyramid(rgba, levels=3, max_size=64)
    assert pyr.size == 64
    text = " ".join(pyr.notes)
    assert "alpha" in text and "cropped" in text and "downscaled" in text
    grey16 = (np.arange(60 * 60, dtype=np.uint16).reshape(60, 60) * 17)
    pyr = surfsynth.analysis_pyramid(grey16, levels=3)
    assert pyr.size == 60 and "grey" in " ".join(pyr.notes)
    assert pyr.grids[0].gaussian[-1].max() <= 1.0


@pytest.mark.parametrize(
    "image, kwargs, exc, fragment",
    [
        (np.zeros((64,)), {}, ValueError, "shape"),
        (np.zeros((2, 64, 64, 3)), {}, ValueError, "shape"),
        (np.zeros((0, 64, 3)), {}, ValueError, "empty"),
        (np.zeros((64, 64, 5)), {}, ValueError, "channels"),
        (np.full((64, 64, 3), np.nan), {}, ValueError, "non-finite"),
        (np.zeros((20, 20, 3)), {"levels": 4}, ValueError, "too small"),
        (np.zeros((64, 64, 3)), {"levels": 0}, ValueError, "levels"),
        (np.zeros((64, 64, 3)), {"levels": 2.5}, TypeError, "levels"),
        (np.zeros((64, 64, 3)), {"upsample": "bogus"}, ValueError, "upsample"),
        (np.zeros((64, 64, 3), np.int64), {}, TypeError, "dtype"),
        ("no/such/file.png", {}, ValueError, "cannot read"),
    ],
)
def test_bad_input_is_a_clear_error(image, kwargs, exc, fragment):
    with pytest.raises(exc, match=fragment):
        surfsynth.analysis_pyramid(image, **kwargs)


def test_input_is_not_modified(rng):
    img = rng.random((64, 64, 3)).astype(np.float32)
    before = img.copy()
    surfsynth.analysis_pyramid(img, levels=3)
    assert np.array_equal(img, before)
