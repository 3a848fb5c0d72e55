"""Synthesis through the Python API (§5), on small flat planes so that it runs in seconds."""
import numpy as np
import pytest

import surfsynth

# The paper's procedure (the exact search): these tests pin its behaviour; test_coherent.py covers the default.
SMALL = dict(levels=3, max_size=32, size=32, search="fast")


@pytest.fixture(scope="module")
def sample():
    rng = np.random.default_rng(5)
    base = rng.random((32, 32, 3)).astype(np.float32)
    # Some spatial structure so that neighbourhoods matter.
    return (base + np.roll(base, 1, 0) + np.roll(base, 1, 1)) / 3


def test_same_seed_same_texture_any_thread_count(sample):
    a = surfsynth.synthesize_plane(sample, seed=3, threads=1, **SMALL)
    b = surfsynth.synthesize_plane(sample, seed=3, threads=2, **SMALL)
    c = surfsynth.synthesize_plane(sample, seed=3, **SMALL)
    assert a.face_colors.dtype == np.float32 and a.face_colors.shape == (len(a.faces), 3)
    assert np.array_equal(a.face_colors, b.face_colors)
    assert np.array_equal(a.face_colors, c.face_colors)
    assert np.array_equal(a.source, b.source)
    d = surfsynth.synthesize_plane(sample, seed=4, **SMALL)
    assert not np.array_equal(a.face_colors, d.face_colors)


def test_stats_are_reported(sample):
    r = surfsynth.synthesize_plane(sample, **SMALL)
    s = r.stats
    assert s["finest_faces"] == len(r.faces) and s["upsample_mode"] == "paper"
    assert s["seconds_total"] > 0 and len(s["candidates"]) == 3 and min(s["candidates"]) > 0
    assert set(s["seconds_by_stage"]) >= {"analysis", "expand", "sampling"}


def test_constant_sample_gives_constant_result():
    flat = np.full((32, 32, 3), [0.2, 0.5, 0.7], np.float32)
    r = surfsynth.synthesize_plane(flat, **SMALL)
    assert np.allclose(r.face_colors, [0.2, 0.5, 0.7], atol=1e-6)


@pytest.mark.parametrize("upsample", ["paper", "centre"])
def test_identity_synthesis_copies_the_sample_exactly(sample, upsample):
    # On the analysis lattice itself, visiting in order and forcing j = i copies every level and
    # every Laplacian child: the result is the sample's finest grid, bit for bit.
    pyr = surfsynth.analysis_pyramid(sample, levels=3, upsample=upsample)
    r = surfsynth.synthesize_on_hierarchy(pyr.hierarchy, sample, upsample=upsample, _debug_identity=True)
    assert np.array_equal(r.face_colors, pyr.grids[0].gaussian[-1])


def test_per_level_penalty_bases(sample):
    a = surfsynth.synthesize_plane(sample, penalty_base=[2.0, 2.0, 1.0], **SMALL)
    b = surfsynth.synthesize_plane(sample, penalty_base=2.0, penalty_levels=[0, 1], **SMALL)
    assert np.array_equal(a.face_colors, b.face_colors), "base 1 is the same as no penalty"
    assert a.stats["penalty_by_level"] == [2.0, 2.0, 1.0]


def test_centre_mode_and_greedy_run(sample):
    r = surfsynth.synthesize_plane(sample, upsample="centre", sampling="greedy", **SMALL)
    assert r.stats["upsample_mode"] == "centre" and r.stats["sampling"] == "greedy"
    assert r.upsample == "centre" and r.analysis.upsample == "centre"  # the pyramid was built in centre mode
    assert r.stats["penalty_by_level"] == [1.0] * SMALL["levels"]  # greedy: no repetition penalty anywhere
    # Every face is a copy of a finest sample face (both lattice orientations, concatenated), so every value
    # lies in the sample's range.
    fine = np.concatenate([g.gaussian[-1] for g in r.analysis.grids])
    assert r.source.shape == (len(r.faces),) and 0 <= r.source.min() and r.source.max() < len(fine)
    assert np.array_equal(r.face_colors, fine[r.source])
    assert (r.face_colors >= sample.min(axis=(0, 1))).all() and (r.face_colors <= sample.max(axis=(0, 1))).all()
    # Reproducible, and each option changes the result: the paper's upsampling, and the penalized sampling,
    # which keeps the sample's histogram closer (lower W1) and covers more of it than greedy copying.
    again = surfsynth.synthesize_plane(sample, upsample="centre", sampling="greedy", **SMALL)
    assert np.array_equal(r.face_colors, again.face_colors) and np.array_equal(r.source, again.source)
    paper = surfsynth.synthesize_plane(sample, upsample="paper", sampling="greedy", **SMALL)
    assert paper.stats["upsample_mode"] == "paper" and not np.array_equal(r.face_colors, paper.face_colors)
    penalized = surfsynth.synthesize_plane(sample, upsample="centre", **SMALL)
    assert penalized.stats["sampling"] != "greedy" and max(penalized.stats["penalty_by_level"]) > 1.0
    assert not np.array_equal(r.face_colors, penalized.face_colors)
    mg, mp = surfsynth.metrics.evaluate(r), surfsynth.metrics.evaluate(penalized)
    assert mp["w1"] < mg["w1"] and mp["coverage"] > mg["coverage"]


def test_penalty_preserves_first_order_statistics(sample):
    pen = surfsynth.synthesize_plane(sample, **SMALL)
    greedy = surfsynth.synthesize_plane(sample, sampling="greedy", **SMALL)
    mp, mg = surfsynth.metrics.evaluate(pen), surfsynth.metrics.evaluate(greedy)
    assert mp["w1"] < mg["w1"]
    assert mp["coverage"] > mg["coverage"]
    assert len(mp["band_energy_ratio"]) == 2 and all(x > 0 for x in mp["band_energy_ratio"])


def test_cancel_is_prompt_and_leaves_nothing(sample):
    calls = []

    def progress(stage, done, total):
        calls.append((stage, done, total))
        return len(calls) < 3

    with pytest.raises(surfsynth.Cancelled):
        surfsynth.synthesize_plane(sample, progress=progress, **SMALL)
    assert len(calls) == 3


def test_progress_reaches_every_level(sample):
    stages = set()
    surfsynth.synthesize_plane(sample, progress=lambda s, d, t: stages.add(s.split(":")[0]) or True, **SMALL)
    assert {"level 0/2", "level 1/2", "level 2/2", "analysis"} <= stages


def test_progress_stages_are_structured(sample):
    """Every report names its stage and, inside the levels, k and K as numbers; the fraction grows."""
    seen = []
    surfsynth.synthesize_plane(sample, progress=lambda s, d, t: seen.append((s, d, t)) or True, **SMALL)
    assert all(isinstance(s, surfsynth.Stage) for s, _, _ in seen)
    levels = {(s.name, s.level) for s, _, _ in seen if s.level is not None}
    assert {("sampling", 0), ("sampling", 1), ("sampling", 2), ("expand", 1), ("expand", 2)} <= levels
    assert all(s.levels == 3 for s, _, _ in seen if s.level is not None)
    assert all(s.levels is None for s, _, _ in seen if s.level is None)
    fractions = [s.fraction(d, t) for s, d, t in seen]
    assert fractions == sorted(fractions) and 0 <= fractions[0] and abs(fractions[-1] - 1.0) < 1e-9
    assert str(surfsynth.Stage("sampling", 1, 3)) == "level 1/2: sampling"


@pytest.mark.parametrize(
    "kwargs, exc, fragment",
    [
        ({"levels": 0}, ValueError, "levels"),
        ({"levels": 11}, ValueError, "levels"),
        ({"sampling": "fancy"}, ValueError, "sampling"),
        ({"upsample": "sideways"}, ValueError, "upsample"),
        ({"penalty_base": 0.5}, ValueError, "penalty_base"),
        ({"penalty_base": float("nan")}, ValueError, "penalty_base"),
        ({"penalty_levels": [7]}, ValueError, "penalty_levels"),
        ({"penalty_base": [2.0, 2.0]}, ValueError, "one value per level"),
        ({"penalty_base": [2.0, "x", 1.0]}, TypeError, "penalty_base"),
        ({"seed": -1}, ValueError, "seed"),
        ({"seed": "x"}, TypeError, "seed"),
        ({"threads": 0}, ValueError, "threads"),
        ({"progress": 5}, TypeError, "progress"),
    ],
)
def test_bad_options_fail_before_any_work(sample, kwargs, exc, fragment):
    calls = []
    opts = dict(SMALL, progress=lambda *a: calls.append(a) or True)
    opts.update(kwargs)
    with pytest.raises(exc, match=fragment):
        surfsynth.synthesize_plane(sample, **opts)
    assert calls == []


def assert_same_picks(a, b):
    assert np.array_equal(a.source, b.source)
    assert np.array_equal(a.rotation, b.rotation)
    assert np.array_equal(a.face_colors, b.face_colors)


@pytest.mark.parametrize("sampling, base", [("penalized", 2.0), ("penalized", 1.25), ("greedy", 2.0)])
def test_fast_search_picks_exactly_what_the_exhaustive_scan_picks(sample, sampling, base):
    opts = dict(SMALL, size=48, sampling=sampling, penalty_base=base)
    del opts["search"]
    fast = surfsynth.synthesize_plane(sample, search="fast", **opts)
    slow = surfsynth.synthesize_plane(sample, search="exhaustive", **opts)
    assert_same_picks(fast, slow)
    assert sum(fast.stats["exact_evaluations"]) > 0


def test_speculative_windows_on_a_closed_mesh_pick_what_the_exhaustive_scan_picks(sample):
    # A closed surface has no wildcard queries: every fast pick goes through a speculative window, and
    # some are searched again at commit (a neighbour changed in the same window, or cmin rose).
    v, f = _sphere(3)
    opts = dict(levels=3, base_faces=320, max_size=32, seed=2, penalty_base=1.5)
    fast = surfsynth.synthesize(v, f, sample, search="fast", threads=2, **opts)
    slow = surfsynth.synthesize(v, f, sample, search="exhaustive", threads=1, **opts)
    assert sum(fast.stats["wildcard_queries"]) == 0
    assert sum(fast.stats["recomputed_queries"]) > 0
    assert_same_picks(fast, slow)


def test_masked_indexes_serve_boundary_queries_exactly():
    # A plane large enough that wildcard patterns along its edges get indexes of their own.
    rng = np.random.default_rng(4)
    img = rng.random((32, 32, 3)).astype(np.float32)
    img = (img + np.roll(img, 1, 0) + np.roll(img, 1, 1)) / 3
    opts = dict(levels=3, size=110, max_size=32, seed=1)
    fast = surfsynth.synthesize_plane(img, search="fast", threads=2, **opts)
    slow = surfsynth.synthesize_plane(img, search="exhaustive", threads=2, **opts)
    st = fast.stats
    assert st["wildcard_patterns"][-1] > 0
    assert st["wildcard_exhaustive"][-1] < st["wildcard_queries"][-1]
    assert_same_picks(fast, slow)


def test_fast_search_is_thread_count_independent_on_a_larger_sample():
    rng = np.random.default_rng(9)
    img = rng.random((64, 64, 3)).astype(np.float32)
    img = (img + np.roll(img, 1, 0) + np.roll(img, 1, 1)) / 3
    a = surfsynth.synthesize_plane(img, levels=3, size=64, search="fast", threads=1)
    b = surfsynth.synthesize_plane(img, levels=3, size=64, search="fast", threads=2)
    assert a.stats["search"] == "fast"
    assert np.array_equal(a.source, b.source) and np.array_equal(a.face_colors, b.face_colors)


def test_coherent_speculative_windows_are_thread_count_independent():
    # From 32,768 finest faces the coherent sampler evaluates windows of visits in parallel and
    # re-evaluates those an earlier visit invalidated: that path must give one thread's result.
    rng = np.random.default_rng(9)
    img = rng.random((64, 64, 3)).astype(np.float32)
    img = (img + np.roll(img, 1, 0) + np.roll(img, 1, 1)) / 3
    a = surfsynth.synthesize_plane(img, levels=3, size=160, threads=1)
    b = surfsynth.synthesize_plane(img, levels=3, size=160, threads=2)
    assert a.stats["search"] == "coherent" and a.hierarchy.face_counts[-1] >= 32768
    assert b.stats["recomputed_queries"][-1] > 0  # windows wider than one visit, some re-evaluated
    assert np.array_equal(a.source, b.source) and np.array_equal(a.face_colors, b.face_colors)


def test_estimate_and_refusal_before_any_work():
    e = surfsynth.estimate(4096, levels=4, sample_size=128)
    assert e["finest_faces"] == 262144 and e["memory_mb"] > 0 and e["seconds"] > 0
    # A mesh adds its surface side (remeshing, subdivision), more for a larger input, in every search.
    for search in ("coherent", "fast"):
        plane = surfsynth.estimate(4096, levels=4, sample_size=128, search=search)["seconds"]
        small = surfsynth.estimate(4096, levels=4, sample_size=128, search=search, input_faces=1000)["seconds"]
        large = surfsynth.estimate(4096, levels=4, sample_size=128, search=search, input_faces=100000)["seconds"]
        assert plane < small < large, (search, plane, small, large)
    v4, f4 = _sphere(2)
    planned = surfsynth.plan(v4, f4, (128, 128), levels=3, base_faces=4096)
    assert planned["seconds"] == surfsynth.estimate(4096, levels=3, sample_size=planned["sample_size"],
                                                    input_faces=len(f4))["seconds"]
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    calls = []
    with pytest.raises(ValueError, match="finest faces"):
        surfsynth.synthesize(v, f, np.zeros((64, 64, 3)), levels=4, scale=1e5, progress=lambda *a: calls.append(a))
    with pytest.raises(ValueError, match="scale"):
        surfsynth.synthesize(v, f, np.zeros((64, 64, 3)), scale=-1.0)
    assert calls == []


def _sphere(n=3):

    from surface_fixtures import sphere

    return sphere(n)


def _disk(n=12):
    """A flat square patch with a boundary, 2 n^2 triangles."""
    y, x = np.mgrid[0:n + 1, 0:n + 1]
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1).astype(float)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, f


@pytest.mark.parametrize("mesh", ["sphere", "disk"])
def test_synthesize_on_a_mesh_end_to_end(sample, mesh):
    v, f = _sphere() if mesh == "sphere" else _disk()
    before = (v.copy(), f.copy())
    r = surfsynth.synthesize(v, f, sample, levels=3, base_faces=200, max_size=32, seed=1)
    assert np.array_equal(v, before[0]) and np.array_equal(f, before[1]), "inputs untouched"
    s = r.stats
    assert s["finest_faces"] == len(r.faces) == len(r.face_colors) == len(r.source)
    assert s["face_counts"][-1] == 16 * s["face_counts"][0]
    assert abs(s["base_faces"] - 200) <= 0.15 * 200
    assert s["upsample_mode"] in ("paper", "centre") and s["remesh"]["two_colourable"] == (s["upsample_mode"] == "paper")
    assert r.face_colors.dtype == np.float32 and (r.face_colors >= 0).all() and (r.face_colors <= 1).all()
    assert r.hierarchy.check() == []
    again = surfsynth.synthesize(v, f, sample, levels=3, base_faces=200, max_size=32, seed=1, threads=1)
    assert np.array_equal(r.face_colors, again.face_colors)
    m = surfsynth.metrics.evaluate(r)
    assert 0 <= m["coverage"] <= 1 and m["w1"] >= 0 and len(m["band_energy_ratio"]) == 2


def test_scale_sets_the_base_face_count(sample):
    v, f = _sphere()
    small = surfsynth.base_faces_for_scale(v, f, 1.0, 32, 3)
    large = surfsynth.base_faces_for_scale(v, f, 2.0, 32, 3)
    assert large == pytest.approx(4 * small)
    r = surfsynth.synthesize(v, f, sample, levels=3, scale=2.0, max_size=32)
    assert abs(r.stats["base_faces"] - large) <= 0.15 * large + 8


def test_bad_meshes_fail_with_the_face_named(sample):
    v, f = _sphere(1)
    bad = f.copy()
    bad[5] = [0, 0, 1]
    with pytest.raises(ValueError, match="5"):  # strict; by default the face is dropped with a note
        surfsynth.synthesize(v, bad, sample, levels=3, base_faces=50, max_size=32, repair=False)
    nan = v.copy()
    nan[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN|finite"):
        surfsynth.synthesize(nan, f, sample, levels=3, base_faces=50, max_size=32)


def test_a_scale_too_small_names_the_smallest_that_works():
    """No silent clamp: the error names the smallest useful scale, and that scale runs."""
    import re

    v, f = _sphere(2)
    sample = np.random.default_rng(2).random((32, 32, 3)).astype(np.float32)
    options = dict(levels=2, max_size=16, search="fast")
    with pytest.raises(ValueError, match="too small") as caught:
        surfsynth.synthesize(v, f, sample, scale=0.01, **options)
    smallest = float(re.search(r"use scale >= ([0-9.e+-]+)", str(caught.value)).group(1))
    planned = surfsynth.plan(v, f, sample.shape[:2], scale=smallest * 1.001, **options)
    assert planned["base_faces"] == surfsynth.limits.MIN_SCALED_BASE_FACES
    with pytest.raises(ValueError, match="too small"):
        surfsynth.plan(v, f, sample.shape[:2], scale=smallest * 0.97, **options)
    r = surfsynth.synthesize(v, f, sample, scale=smallest * 1.001, **options)
    assert r.stats["base_faces_requested"] == surfsynth.limits.MIN_SCALED_BASE_FACES


def test_plan_is_what_synthesize_does():
    """The forecast the add-on shows comes from the sizes synthesize itself chooses."""
    v, f = _sphere(3)
    sample = np.random.default_rng(3).random((48, 40, 3)).astype(np.float32)
    planned = surfsynth.plan(v, f, sample.shape[:2], levels=3, scale=2.0, search="fast")
    r = surfsynth.synthesize(v, f, sample, levels=3, scale=2.0, search="fast")
    assert planned["base_faces"] == r.stats["base_faces_requested"]
    assert planned["sample_size"] == r.stats["sample_size"] == 40
    assert planned["seconds"] == r.stats["estimate"]["seconds"] and planned["memory_mb"] == r.stats["estimate"]["memory_mb"]


def test_every_synthesis_option_comes_from_the_cores_table():
    """One table (SynthesisOptions.FIELDS, synthesis_options.hpp) gives each option its keyword, check,
    limits entry, docs and stats: a row the package does not know of cannot exist."""
    fields = surfsynth.SynthesisOptions.FIELDS
    assert len(fields) >= 14
    defaults = surfsynth.SynthesisOptions()
    sample = np.random.default_rng(2).random((16, 16, 3)).astype(np.float32)
    for name, kind, lowest, highest, choices, default, doc, _ in fields:
        assert getattr(defaults, name) == default, name
        assert getattr(surfsynth.limits, "DEFAULT_" + name.upper()) == default, name
        assert f"    {name} (" in surfsynth.synthesize.__doc__ and doc in surfsynth.synthesize.__doc__, name
        if kind in ("int", "float") and name not in ("seed", "threads"):
            bad = highest + 1 if highest < 1e6 else lowest - 1
            with pytest.raises(ValueError, match=name):
                surfsynth.synthesis_options(**{name: int(bad) if kind == "int" else bad})
        if kind == "choice":
            with pytest.raises(ValueError, match=f"{name} must be one of"):
                surfsynth.synthesis_options(**{name: "no such mode"})
            assert choices[0] in doc or default in choices
    with pytest.raises(TypeError, match="unknown synthesis option 'coherence'"):
        surfsynth.synthesis_options(coherence=3)
    # An options object and keywords together: the keywords win, the object is not changed.
    chosen = surfsynth.SynthesisOptions()
    chosen.search, chosen.passes = "fast", 2
    r = surfsynth.synthesize_plane(sample, chosen, levels=2, size=16, seed=5)
    assert r.stats["options"]["search"] == "fast" and r.stats["options"]["seed"] == 5
    assert chosen.seed == 0 and chosen.search == "fast"
    assert set(r.stats["options"]) == {f[0] for f in fields}
    assert set(r.stats["level_stats"][0]) >= {"faces", "candidates", "seconds", "exact_evaluations"}
    # The object's per-level lists are kept unless a keyword replaces them.
    levelled = surfsynth.SynthesisOptions()
    levelled.penalty_levels = [1]
    r = surfsynth.synthesize_plane(sample, levelled, levels=2, size=16, search="fast")
    assert r.stats["penalty_levels"] == [1] and r.stats["penalty_by_level"][0] == 1.0
    r = surfsynth.synthesize_plane(sample, levelled, levels=2, size=16, search="fast", penalty_levels=[0])
    assert r.stats["penalty_levels"] == [0]
    # The C++ check reads the same table: an object set out of range by hand is refused at the call.
    wrong = surfsynth.SynthesisOptions()
    wrong.coherence_k = 0
    with pytest.raises(ValueError, match="coherence_k must be between 1 and"):
        surfsynth.synthesize_plane(sample, wrong, levels=2, size=16)
    # The mode names are the core's enums' names.
    assert [m.name for m in surfsynth._core.SearchMode.__members__.values()] == list(surfsynth.synthesis.SEARCH_MODES)
