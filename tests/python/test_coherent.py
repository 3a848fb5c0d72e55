"""search="coherent" and its source coordinates: every finest face knows where in the user's sample
image it reads, picks continue each other, and bake_texture renders the sample's own pixels."""
import numpy as np
import pytest

import surfsynth


def structured(shape, seed=5):
    rng = np.random.default_rng(seed)
    base = rng.random(shape).astype(np.float32)
    for _ in range(2):  # some spatial structure so that neighbourhoods matter
        base = (base + np.roll(base, 1, 0) + np.roll(base, 1, 1)) / 3
    return base


def bilinear(image, x, y):
    """The input image read at pixel coordinates (x right, y down, pixel centres at +1/2)."""
    h, w = image.shape[:2]
    u = np.clip(x - 0.5, 0, w - 1)
    v = np.clip(y - 0.5, 0, h - 1)
    x0 = np.minimum(u.astype(int), w - 1)
    y0 = np.minimum(v.astype(int), h - 1)
    x1 = np.minimum(x0 + 1, w - 1)
    y1 = np.minimum(y0 + 1, h - 1)
    fx = (u - x0)[:, None]
    fy = (v - y0)[:, None]
    top = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    bottom = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def square_mesh(m):
    v = np.array([[0, 0, 0], [m, 0, 0], [m, m, 0], [0, m, 0]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    return v, f, (v[:, :2] / m)[f].astype(np.float32)


def test_coherent_is_the_default_and_keeps_large_samples():
    sample = structured((200, 200, 3))
    r = surfsynth.synthesize_plane(sample, size=64, levels=3)
    assert r.stats["search"] == "coherent"
    assert r.stats["sample_size"] == 200  # exact searches would cut it to 128
    assert r.source_coords.shape == (len(r.faces), 3, 2) and r.source_coords.dtype == np.float32
    assert 0.0 <= r.stats["coherence"] <= 1.0


@pytest.mark.parametrize("search", ["coherent", "fast"])
def test_every_face_reads_its_own_value_through_its_coordinates(search):
    # The finest analysis value of a face is the sample read bilinearly at the face's centroid, so the
    # centroid of a face's source coordinates, read in the input image as given (here not square:
    # centre-cropped, and with grid 1 rotated by 90 degrees), gives back the face's colour.
    image = structured((40, 52, 3), seed=2)
    r = surfsynth.synthesize_plane(image, size=32, levels=3, seed=4, search=search, max_size=0)
    centre = r.source_coords.mean(axis=1).astype(np.float64)
    assert centre[:, 0].min() >= 6 - 1e-3 and centre[:, 0].max() <= 46 + 1e-3  # inside the 40 px crop
    expected = bilinear(image.astype(np.float64), centre[:, 0], centre[:, 1])
    assert np.abs(expected - r.face_colors).max() < 1e-4
    assert len(np.unique(r.source // (len(r.analysis.hierarchy.faces(-1))))) == 2  # both grids used


def test_coordinates_map_back_through_a_downscale():
    image = structured((96, 96, 3), seed=3)
    r = surfsynth.synthesize_plane(image, size=32, levels=3, seed=1, max_size=48)
    centre = r.source_coords.mean(axis=1).astype(np.float64)
    assert centre.min() >= 0 and centre.max() <= 96
    # The prepared sample is the 2 x 2 area mean of the input: read it at half the coordinates.
    small = image.reshape(48, 2, 48, 2, 3).mean(axis=(1, 3))
    expected = bilinear(small.astype(np.float64), centre[:, 0] / 2, centre[:, 1] / 2)
    assert np.abs(expected - r.face_colors).max() < 1e-4


def test_coherent_copies_hold_together_and_the_exact_search_does_not():
    sample = structured((64, 64, 3))
    coherent = surfsynth.synthesize_plane(sample, size=64, levels=3, seed=2)
    exact = surfsynth.synthesize_plane(sample, size=64, levels=3, seed=2, search="fast", max_size=64)
    assert coherent.stats["coherence"] > 0.6
    assert exact.stats["coherence"] < 0.4
    loose = surfsynth.synthesize_plane(sample, size=64, levels=3, seed=2, coherence_bias=0.0)
    assert loose.stats["coherence"] < coherent.stats["coherence"]


def test_same_seed_same_texture_any_thread_count_coherent():
    sample = structured((64, 64, 3))
    a = surfsynth.synthesize_plane(sample, size=48, levels=3, seed=3, threads=1)
    b = surfsynth.synthesize_plane(sample, size=48, levels=3, seed=3, threads=2)
    c = surfsynth.synthesize_plane(sample, size=48, levels=3, seed=3)
    for other in (b, c):
        assert np.array_equal(a.face_colors, other.face_colors)
        assert np.array_equal(a.source, other.source) and np.array_equal(a.rotation, other.rotation)
        assert np.array_equal(a.source_coords, other.source_coords)
    d = surfsynth.synthesize_plane(sample, size=48, levels=3, seed=4)
    assert not np.array_equal(a.source, d.source)
    # On a curved surface too, where framed matching's frames differ between neighbours.
    from surface_fixtures import sphere
    v, f = sphere(2)
    runs = [surfsynth.synthesize(v, f, sample, levels=3, base_faces=400, seed=5, threads=t) for t in (1, 2)]
    assert runs[0].stats["coherent_options"]["continuation"] == "framed"
    assert np.array_equal(runs[0].face_colors, runs[1].face_colors)
    assert np.array_equal(runs[0].source_coords, runs[1].source_coords)


def test_identity_bake_gives_back_the_sample_pixels():
    sample = structured((64, 64, 3), seed=8)
    plane = surfsynth.HierarchyView(surfsynth._core.lattice_hierarchy(64, 3))
    r = surfsynth.synthesize_on_hierarchy(plane, sample, max_size=64, search="fast", _debug_identity=True)
    v, f, uv = square_mesh(64)
    b = surfsynth.bake_texture(r, v, f, uv, size=64, margin=0)
    inner = (slice(4, -4), slice(4, -4))  # the lattice leaves thin slivers at the square's sides
    assert np.abs(b.image[inner] - sample[inner]).max() < 1e-6
    flat = surfsynth.bake_texture(r, v, f, uv, size=64, margin=0, mode="faces")
    assert np.abs(flat.image[inner] - sample[inner]).max() > 0.01  # one value per face is not the sample


def test_bake_texture_modes_channels_and_seams():
    grey = structured((64, 64, 1), seed=6)
    r = surfsynth.synthesize_plane(grey, size=48, levels=3, seed=1)
    v, f, uv = square_mesh(48)
    sharp = surfsynth.bake_texture(r, v, f, uv, size=96, margin=2, seam_band=0.0)
    soft = surfsynth.bake_texture(r, v, f, uv, size=96, margin=2)
    assert sharp.image.shape == (96, 96, 1) and sharp.image.dtype == np.float32
    assert sharp.stats["texels_blended"] == 0 < soft.stats["texels_blended"]
    assert not np.array_equal(sharp.image, soft.image)
    faces = surfsynth.bake_texture(r, v, f, uv, size=96, margin=2, mode="faces")
    old = surfsynth.bake(r.vertices, r.faces, r.face_colors, v, f, uv, size=96, margin=2)
    assert faces.image.shape == (96, 96, 3) and np.array_equal(faces.image, old.image)
    for filt in ("auto", "nearest", "bilinear", "bicubic"):
        b = surfsynth.bake_texture(r, v, f, uv, size=32, margin=0, filter=filt)
        assert np.isfinite(b.image).all()


def test_seam_band_turns_cuts_into_ramps():
    # A smooth sample: jumps between neighbouring texels of a magnified bake come from cuts between
    # copies, and the band spreads each over several texels.
    y, x = np.mgrid[0:64, 0:64]
    smooth = (0.5 + 0.4 * np.sin(x / 4.0) * np.cos(y / 5.0))[:, :, None].astype(np.float32)
    r = surfsynth.synthesize_plane(smooth, size=48, levels=3, seed=1)
    v, f, uv = square_mesh(48)

    def jumps(seam_band):
        img = surfsynth.bake_texture(r, v, f, uv, size=384, margin=0, seam_band=seam_band).image[8:-8, 8:-8, 0]
        return np.percentile(np.concatenate([np.abs(np.diff(img, axis=0)).ravel(),
                                             np.abs(np.diff(img, axis=1)).ravel()]), 99.9)

    assert jumps(0.5) < 0.8 * jumps(0.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(mode="pixels"), "mode"), (dict(filter="lanczos"), "filter"), (dict(map="conformal"), "map"),
    (dict(seam_band=0.7), "seam_band"), (dict(size=0), "size"),
])
def test_bake_texture_rejects_bad_options(kwargs, message):
    r = surfsynth.synthesize_plane(structured((32, 32, 3)), size=32, levels=3)
    v, f, uv = square_mesh(32)
    with pytest.raises(ValueError, match=message):
        surfsynth.bake_texture(r, v, f, uv, **kwargs)


def test_bake_texture_needs_a_result():
    v, f, uv = square_mesh(8)
    with pytest.raises(TypeError, match="SynthesisResult"):
        surfsynth.bake_texture(None, v, f, uv)


@pytest.mark.parametrize("kwargs, message", [
    (dict(coherence_k=0), "coherence_k"), (dict(passes=0), "passes"), (dict(random_candidates=-1), "random"),
    (dict(coherence_bias=-1.0), "coherence_bias"), (dict(search="approximate"), "search"),
])
def test_coherent_options_are_validated(kwargs, message):
    with pytest.raises(ValueError, match=message):
        surfsynth.synthesize_plane(structured((32, 32, 3)), size=32, levels=3, **kwargs)


def test_cancel_in_coherent_sampling():
    calls = []

    def progress(stage, done, total):
        calls.append(stage)
        return not stage.startswith("level 2")

    with pytest.raises(surfsynth.Cancelled):
        surfsynth.synthesize_plane(structured((64, 64, 3)), size=64, levels=3, progress=progress)
    assert any(s.startswith("level 2") for s in calls)


def test_a_large_sample_is_analysed_at_the_size_the_face_budget_allows():
    from surface_fixtures import sphere

    v, f = sphere(2)
    image = structured((256, 256, 3))
    r = surfsynth.synthesize(v, f, image, levels=3, scale=3.0, face_budget=16384)
    assert r.stats["sample_size"] < 256
    assert r.stats["finest_faces"] <= 1.3 * 16384
    assert any("face budget" in note for note in r.stats["notes"])
    # The coordinates still point into the full-resolution input.
    assert r.source_coords.max() > 200
    with pytest.raises(ValueError, match="face_budget"):
        surfsynth.synthesize(v, f, image, levels=3, scale=3.0, face_budget=0)


def _anisotropy(result):
    """Per face: the ratio of the singular values of the map from the surface triangle to its source
    coordinates (1 for a copy that keeps the sample's shape)."""
    p = result.vertices[result.faces][:, :, :2]
    c = result.source_coords.astype(np.float64)
    a = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], 2)
    b = np.stack([c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]], 2)
    sv = np.linalg.svd(b @ np.linalg.inv(a), compute_uv=False)
    return sv[:, 0] / sv[:, 1]


def _remeshed_square(n=8):
    xs, ys = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], 1)
    quads = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
             for j in range(n) for i in range(n)]
    return v, np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], np.int32)


def test_unfolded_copies_keep_the_sample_undistorted_on_a_remeshed_surface():
    # A flat square, remeshed: its faces are not equilateral, so copies that follow the lattice's
    # connectivity are stretched face by face; unfolded and framed copies are similarities of the surface.
    v, f = _remeshed_square()
    sample = structured((64, 64, 3))
    common = dict(levels=3, base_faces=300, seed=1)
    framed = surfsynth.synthesize(v, f, sample, **common)
    unfolded = surfsynth.synthesize(v, f, sample, continuation="unfolded", **common)
    lattice = surfsynth.synthesize(v, f, sample, continuation="lattice", **common)
    geometric = surfsynth.synthesize(v, f, sample, continuation="geometric", **common)
    assert framed.stats["coherent_options"]["continuation"] == "framed"  # the default
    assert unfolded.stats["coherent_options"]["continuation"] == "unfolded"
    assert np.percentile(_anisotropy(framed), 99) < 1.01
    assert np.percentile(_anisotropy(unfolded), 99) < 1.01
    assert np.median(_anisotropy(lattice)) > 1.05
    assert np.percentile(_anisotropy(geometric), 99) < 1.01
    # From one random pick per face (the lattice continuation has no start patches: no copy frames),
    # unfolded makes the same picks as lattice, rendered differently.
    single = surfsynth.synthesize(v, f, sample, continuation="unfolded", start_patch_area=0, **common)
    assert np.array_equal(single.source, lattice.source)
    with pytest.raises(ValueError, match="continuation"):
        surfsynth.synthesize(v, f, sample, continuation="walk", **common)


def test_framed_matching_keeps_what_each_copy_shows():
    # Framed matching reads every value through the copy's map, so a face's colour is the sample at
    # its copy's centroid (up to the plane field's interpolation); matched on the lattice, a copy
    # that has drifted from its walk's face carries the value of pixels it does not show.
    v, f = _remeshed_square()
    sample = structured((64, 64, 3))
    common = dict(levels=3, base_faces=300, seed=1)
    error = {}
    for continuation in ("framed", "unfolded"):
        r = surfsynth.synthesize(v, f, sample, continuation=continuation, **common)
        centre = r.source_coords.astype(np.float64).mean(axis=1)
        shown = bilinear(sample, centre[:, 0], centre[:, 1])
        error[continuation] = float(np.abs(shown - r.face_colors).mean())
    assert error["framed"] < 0.03
    assert error["framed"] < 0.5 * error["unfolded"], error


def test_unfolded_copies_stay_over_their_sources_on_a_curved_surface():
    # Long patches on a sphere: each copy is re-anchored where its extended map drifts more than
    # 1.5 lattice edges from the analysis face it matched, so every corner reads inside the sample.
    from surface_fixtures import sphere

    v, f = sphere(3)
    sample = structured((48, 48, 3))
    r = surfsynth.synthesize(v, f, sample, levels=3, base_faces=1500, seed=2)
    c = r.source_coords.reshape(-1, 2)
    assert c.min() > -2.5 and c.max() < 48 + 2.5
    centre = r.source_coords.mean(axis=1)
    assert r.stats["coherence"] > 0.5
    assert centre.min() > 0 and centre.max() < 48


def flat_square(n=16):
    """The unit square in (n x n) x 2 triangles, with UV = (x, y) per corner."""
    xs = np.linspace(0.0, 1.0, n + 1)
    v = np.array([[x, y, 0.0] for y in xs for x in xs])
    f = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            f += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    f = np.array(f, np.int32)
    return v, f, v[:, :2][f].astype(np.float32)


def texel_turns(r):
    """Per finest face of a result on the flat square, the turn (degrees, 0..360) at which a bake with
    UV = (x, y) shows the sample: the angle of the texel -> input-image map (texel rows run down)."""
    p = r.vertices[r.faces][:, :, :2]
    s = r.source_coords.astype(np.float64)
    dp = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], -1)
    ds = np.stack([s[:, 1] - s[:, 0], s[:, 2] - s[:, 0]], -1)
    a = ds @ np.linalg.inv(dp) @ np.diag([1.0, -1.0])
    return np.degrees(np.arctan2(a[:, 1, 0], a[:, 0, 0])) % 360, np.linalg.det(a)


def test_uv_target_turns_every_copy_to_the_texel_grid():
    # Given the UV layout it will be baked to, every copy shows the sample unturned or turned a
    # quarter (the two orientations whole pixels can copy); without it, copies take the base
    # triangles' own orientations, any angle.
    sample = structured((64, 64, 3), seed=3)
    v, f, uv = flat_square()
    aligned = surfsynth.synthesize(v, f, sample, levels=3, scale=3.0, seed=2, uv_target=(v, f, uv))
    free = surfsynth.synthesize(v, f, sample, levels=3, scale=3.0, seed=2)
    turns, det = texel_turns(aligned)
    off = np.minimum(np.abs(turns - 0), np.minimum(np.abs(turns - 90), np.abs(turns - 360)))
    # All but the rare fresh copy whose matched rotation would need more than 45 degrees (kept as matched).
    assert np.mean(off < 0.05) > 0.99, np.percentile(off, [50, 99, 100])
    assert np.all(det > 0)  # rotations, not mirror images
    assert 0.2 < np.mean(np.abs(turns - 90) < 0.05) < 0.8  # both orientations are used
    free_turns, _ = texel_turns(free)
    free_off = np.minimum(np.abs(free_turns % 90), 90 - np.abs(free_turns % 90))
    assert np.mean(free_off < 1.0) < 0.2


def test_uv_target_makes_the_bake_copy_whole_pixels():
    # At one texel per sample pixel, aligned copies are read as whole pixels: a bake of the pixel
    # coordinates themselves shows long runs of neighbouring texels one pixel apart.
    n = 64
    sample = structured((n, n, 3), seed=3)
    v, f, uv = flat_square()
    scale = 2 * np.sqrt(2) * 2  # four sample widths across the square: 256 texels, 64 px sample
    coords = np.stack(np.meshgrid(np.arange(n), np.arange(n)) + [np.zeros((n, n))], -1).astype(np.float32)
    steps = {}
    for name, target in (("aligned", (v, f, uv)), ("free", None)):
        r = surfsynth.synthesize(v, f, sample, levels=3, scale=scale, seed=2, uv_target=target)
        r.sample_image = coords
        c = surfsynth.bake_texture(r, v, f, uv, size=256, margin=0, seam_band=0).image[:, :, :2]
        step = np.abs(np.diff(c, axis=1)).sum(-1)
        steps[name] = np.mean(np.isclose(step, 1.0))
    assert steps["aligned"] > 0.8, steps
    assert steps["free"] < 0.5, steps


def test_the_bake_target_given_once_and_a_word_when_the_copies_were_not_turned_to_it():
    sample = structured((32, 32, 3), seed=4)
    v, f, uv = flat_square(8)
    aligned = surfsynth.synthesize(v, f, sample, levels=2, scale=2 * np.sqrt(2), seed=1, uv_target=(v, f, uv))
    assert aligned.uv_target is not None
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the crisp path is silent
        once = surfsynth.bake_texture(aligned, size=64)
        again = surfsynth.bake_texture(aligned, v, f, uv, size=64)
    assert np.array_equal(once.image, again.image) and not once.stats.get("notes")
    other_uv = uv * 0.5
    with pytest.warns(UserWarning, match="another UV map"):
        moved = surfsynth.bake_texture(aligned, v, f, other_uv, size=64)
    assert any("another UV map" in n for n in moved.stats["notes"])
    free = surfsynth.synthesize(v, f, sample, levels=2, scale=2 * np.sqrt(2), seed=1)
    assert free.uv_target is None
    with pytest.warns(UserWarning, match="not turned to this target"):
        surfsynth.bake_texture(free, v, f, uv, size=64)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # flat face colours read no copies
        surfsynth.bake_texture(free, v, f, uv, size=64, mode="faces")
    with pytest.raises(ValueError, match="no bake target"):
        surfsynth.bake_texture(free, size=64)
    with pytest.raises(ValueError, match="all of target_vertices"):
        surfsynth.bake_texture(aligned, v, f, size=64)


@pytest.mark.parametrize("uv_target, error", [
    ("uvs", TypeError), ((np.zeros((3, 3)),), TypeError),
    ((np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((2, 3, 2))), ValueError),
    ((np.zeros((3, 3)), np.array([[0, 1, 5]]), np.zeros((1, 3, 2))), ValueError),
    ((np.full((3, 3), np.nan), np.array([[0, 1, 2]]), np.zeros((1, 3, 2))), ValueError),
])
def test_uv_target_is_checked(uv_target, error):
    v, f, _ = flat_square(2)
    with pytest.raises(error, match="uv_target"):
        surfsynth.synthesize(v, f, structured((32, 32, 3)), levels=2, base_faces=64, uv_target=uv_target)


def test_uv_target_with_an_exact_search_is_noted_unused():
    v, f, uv = flat_square(4)
    r = surfsynth.synthesize(v, f, structured((32, 32, 3)), levels=2, base_faces=64, search="fast",
                             uv_target=(v, f, uv))
    assert any("uv_target unused" in n for n in r.stats["notes"]), r.stats["notes"]


def test_band_energies_of_the_sample_itself_laid_on_a_surface_are_one():
    # metrics' band energies compare the result's pyramid on the surface with the sample's on the
    # lattice. The sample itself, laid flat on the remeshed square (read bilinearly and periodically at
    # each finest face's centroid), must score 1 at every band. With the paper's kernels (sigma the
    # largest adjacent-centroid distance, an outlier on a remeshed surface) it scored about 0.5 at the
    # coarsest band and 2 at the finest, which is why the measure uses mean-width kernels.
    from surfsynth import metrics
    m = 64
    sample = structured((m, m, 3), seed=8)  # periodic: built from rolls
    v, f, uv = flat_square()
    r = surfsynth.synthesize(v, f, sample, levels=4, seed=1, scale=2 * np.sqrt(2), uv_target=(v, f, uv))
    h = r.hierarchy
    centroid = h.centroids(h.levels - 1)[:, :2] * 2 * m  # the sample spans half the square
    x, y = np.mod(centroid[:, 0] - 0.5, m), np.mod(centroid[:, 1] - 0.5, m)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x1, y1 = (x0 + 1) % m, (y0 + 1) % m
    laid = ((sample[y0, x0] * (1 - fx) + sample[y0, x1] * fx) * (1 - fy)
            + (sample[y1, x0] * (1 - fx) + sample[y1, x1] * fx) * fy).astype(np.float32)
    lattice = r.analysis.hierarchy
    areas = [lattice.areas(k) for k in range(lattice.levels)]
    theirs = np.mean([metrics.band_energy(g, areas) for g in r.analysis.grids], axis=0)
    ratios = np.array(metrics.surface_band_energies(h, laid, r.upsample)) / theirs
    assert np.all(np.abs(ratios - 1) < 0.1), ratios
    paper = h.laplacian_pyramid(laid, upsample=r.upsample, kernel_width="largest")
    paper_ratios = np.array(metrics.band_energy(paper, [h.areas(k) for k in range(h.levels)])) / theirs
    assert np.max(np.abs(paper_ratios - 1)) > 0.3, paper_ratios
    # and the result itself keeps the sample's coarse bands
    coarse = metrics.evaluate(r)["band_energy_ratio"][:-1]
    assert all(0.7 < x < 1.3 for x in coarse), coarse
    with pytest.raises(ValueError, match="kernel_width"):
        h.laplacian_pyramid(laid, kernel_width="widest")


def test_start_patches_give_larger_patches():
    # The coarsest level starts from random patches (start_patch_area, in sample areas) instead of one
    # random pick per face: the result has fewer, larger copied patches, and the same seed gives the
    # same texture.
    sample = structured((128, 128, 3), seed=6)
    v, f, uv = flat_square()
    common = dict(levels=4, seed=2, scale=2 * np.sqrt(2), uv_target=(v, f, uv))
    patched = surfsynth.synthesize(v, f, sample, **common)
    assert patched.stats["coherent_options"]["start_patch_area"] == surfsynth.limits.DEFAULT_START_PATCH_AREA > 0
    single = surfsynth.synthesize(v, f, sample, start_patch_area=0, **common)

    from copy_patches import patch_labels

    def patch_size(r):  # area-weighted mean patch size, in faces: what a random face's patch holds
        _, sizes = np.unique(patch_labels(r.faces, r.source_coords, tolerance=0.05), return_counts=True)
        return float(np.sum(sizes.astype(np.float64) ** 2) / np.sum(sizes))

    assert patch_size(patched) > 1.5 * patch_size(single), (patch_size(patched), patch_size(single))
    again = surfsynth.synthesize(v, f, sample, threads=1, **common)
    assert np.array_equal(again.source_coords, patched.source_coords)
    for bad in (-0.1, 100, True, "big"):
        with pytest.raises(ValueError, match="start_patch_area"):
            surfsynth.synthesize(v, f, sample, start_patch_area=bad, **common)
