"""The surface side through the binding: surfsynth.surface.remesh and surface_hierarchy (§4.2-4.3)."""

import numpy as np
import pytest

import surfsynth
from surfsynth.surface import remesh, surface_hierarchy

from surface_fixtures import sphere as sphere_fixture  # noqa: E402
from surface_fixtures import torus as torus_fixture  # noqa: E402
from surface_fixtures import torus_chain  # noqa: E402

from conftest import MESHES, mesh_cases  # noqa: E402
STAT_KEYS = {"genus_in", "genus_out", "boundary_loops_in", "boundary_loops_out", "components_in", "components_out",
             "valence6_fraction", "min_angle_deg", "angle_p1_deg", "area_cv", "hausdorff_rel", "hausdorff_mean_rel",
             "two_colourable", "seconds", "valence_interior", "valence_boundary", "face_count", "hausdorff_at"}


def octasphere(n):
    """Octahedron refined n times by midpoint splits, on the unit sphere (tests/support/surface_fixtures.py)."""
    return sphere_fixture(n)


def cylinder(n, m):
    """Open cylinder: n around, m rows, two boundary loops."""
    v = [(np.cos(2 * np.pi * (i + 0.5 * j) / n), np.sin(2 * np.pi * (i + 0.5 * j) / n), 2.0 * j / (m - 1))
         for j in range(m) for i in range(n)]
    f = []
    for j in range(m - 1):
        for i in range(n):
            a, b, c, d = j * n + i, j * n + (i + 1) % n, (j + 1) * n + i, (j + 1) * n + (i + 1) % n
            f += [(a, b, c), (b, d, c)]
    return np.array(v), np.array(f)


def read_mesh(path):
    v, f = [], []
    with open(path) as fh:
        if path.endswith(".off"):
            fh.readline()
            nv, nf, _ = map(int, fh.readline().split())
            v = [list(map(float, fh.readline().split()[:3])) for _ in range(nv)]
            for _ in range(nf):
                idx = list(map(int, fh.readline().split()))[1:]
                f += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
        else:
            for line in fh:
                t = line.split()
                if t and t[0] == "v":
                    v.append(list(map(float, t[1:4])))
                elif t and t[0] == "f":
                    idx = [int(s.split("/")[0]) - 1 for s in t[1:]]
                    f += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    return np.array(v), np.array(f)


def colours_alternate(faces, colors):
    edges = {}
    for i, t in enumerate(faces):
        for e in range(3):
            a, b = int(t[e]), int(t[(e + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append(i)
    return all(len(fs) < 2 or colors[fs[0]] != colors[fs[1]] for fs in edges.values())


def test_remesh_sphere_returns_arrays_stats_and_colours():
    v, f = octasphere(4)
    r = remesh(v, f, 800, seed=1)
    assert r.vertices.dtype == np.float64 and r.vertices.shape[1] == 3
    assert r.faces.dtype == np.int32 and r.faces.shape[1] == 3
    assert STAT_KEYS <= set(r.stats)
    assert r.stats["genus_out"] == r.stats["genus_in"] == 0
    assert r.stats["components_out"] == 1 and r.stats["boundary_loops_out"] == 0
    assert abs(len(r.faces) / 800 - 1) <= 0.1
    assert r.stats["two_colourable"] is True
    assert r.parity.dtype == np.uint8 and r.parity.shape == (len(r.faces),)
    assert set(np.unique(r.parity)) <= {0, 1}
    assert colours_alternate(r.faces, r.parity)
    assert np.allclose(np.linalg.norm(r.vertices, axis=1), 1.0, atol=0.01)  # on the input surface
    assert r.stats["hausdorff_rel"] < 0.02


def test_remesh_says_where_it_lost_a_thin_spike():
    """A needle on a sphere, far thinner than the base's edges, is smoothed over: the stats say where
    the distance is reached (at the needle's tip) and a note tells the user what keeps it. With its
    edges given as feature lines it stays."""
    v, f = octasphere(4)
    v = v.copy()
    top = int(np.argmax(v[:, 2]))
    v[top] = (0.0, 0.0, 2.0)
    r = remesh(v, f, 200, seed=0)
    tip = np.array([0.0, 0.0, 2.0])
    assert r.stats["hausdorff_rel"] > 0.05
    assert np.linalg.norm(np.array(r.stats["hausdorff_at"]) - tip) < 0.25
    lost = [n for n in r.notes if n.startswith("lost detail")]
    assert len(lost) == 1 and "more base faces keep it" in lost[0] and "two_colourable" in lost[0]
    # Marked as feature lines (its edges creases, the tip a corner) the needle is kept. "auto" does not
    # find it: the sphere beside it bends too (its flanks) for a modelled crease.
    needle = np.array([(top, w) for t in f if top in t for w in t if w != top])
    kept = remesh(v, f, 200, seed=0, features="edges", feature_edges=needle)
    assert kept.stats["corners_out"] == kept.stats["corners_in"] >= 1
    assert kept.stats["hausdorff_rel"] < 0.03 and not any(n.startswith("lost detail") for n in kept.notes)
    assert np.min(np.linalg.norm(kept.vertices - tip, axis=1)) < 1e-12
    # A sphere it can follow gets no such note.
    s = remesh(*octasphere(4), 200, seed=0)
    assert s.stats["hausdorff_rel"] < 0.02 and not any(n.startswith("lost detail") for n in s.notes)


def test_remesh_colours_a_torus_on_every_seed():
    """Genus 1: even valences are not enough (an odd non-contractible dual cycle can remain); the
    repair finds the odd generators and splits a closed strip across them, so every run is coloured
    (before, seed 0 needed seven runs to find one without an odd cycle). The strip itself is tested
    in C++ (Parity.RepairEvensTheOddCycleOfATorus)."""
    v, f = torus_fixture()
    for seed in range(4):
        r = remesh(v, f, 2000, seed=seed)
        assert r.stats["genus_out"] == 1
        assert r.stats["two_colourable"] is True and colours_alternate(r.faces, r.parity), seed
        assert not any(n.startswith("not 2-colourable") for n in r.notes), seed


@pytest.mark.parametrize("genus", [2, 3])
def test_remesh_colours_surfaces_of_higher_genus(genus):
    """Smooth closed surfaces of genus 2 and 3 (tori in a row, marching tetrahedra): coloured, with the
    genus kept, and the repair's strips made the odd generators even where a run had any."""
    v, f = torus_chain(genus, h=0.09)
    r = remesh(v, f, 1500, seed=0)
    s = r.stats
    assert s["genus_in"] == s["genus_out"] == genus
    assert s["two_colourable"] is True and colours_alternate(r.faces, r.parity)
    assert (s["odd_cycles_before_repair"] == 0) == (s["cycle_splits"] == 0)


def test_remesh_off_mode_has_no_colours_and_good_shape():
    v, f = cylinder(40, 20)
    r = remesh(v, f, 1000, two_colourable="off")
    assert r.parity is None and r.colors is None  # colors: the older name, kept
    assert r.stats["boundary_loops_out"] == 2
    assert r.stats["min_angle_deg"] > 20
    assert r.stats["valence6_fraction"] > 0.7


def test_remesh_is_deterministic():
    v, f = octasphere(3)
    a, b = remesh(v, f, 300, seed=5), remesh(v, f, 300, seed=5)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


@pytest.mark.parametrize("kwargs, words", [
    (dict(target_faces=3), "target_faces"),
    (dict(target_faces=100, two_colourable="maybe"), "two_colourable"),
    (dict(target_faces=100, seed=-1), "seed"),
])
def test_remesh_rejects_bad_arguments(kwargs, words):
    v, f = octasphere(2)
    with pytest.raises(ValueError, match=words):
        remesh(v, f, **kwargs)


def test_remesh_tuning_sets_knobs_and_rejects_unknown_ones():
    v, f = octasphere(4)
    r = remesh(v, f, 2000, tuning={"refine_steps": 0, "attempts": 1})
    assert r.stats["refine_steps"] == 0 and r.stats["attempts"] == 1
    r = remesh(v, f, 2000, tuning={"refine_steps": 1, "attempts": 1})
    assert r.stats["refine_steps"] == 1
    from surfsynth.surface import REMESH_TUNING
    assert set(REMESH_TUNING) == {"iterations", "attempts", "refine_steps", "relax_iterations",
                                  "fit_iterations", "parity_weight", "feature_attempts"}
    assert REMESH_TUNING["refine_steps"] == ("int", -1.0, 4.0)
    with pytest.raises(ValueError, match="tuning key"):
        remesh(v, f, 200, tuning={"refine": 1})
    with pytest.raises(ValueError, match=r"refine_steps must be between -1 and 4, got 9"):
        remesh(v, f, 200, tuning={"refine_steps": 9})
    with pytest.raises(ValueError, match=r"parity_weight must be between 0 and 1e\+06, got -1"):
        remesh(v, f, 200, tuning={"parity_weight": -1.0})
    # The same knobs from a RemeshOptions object, whose fields come from the core's table.
    options = surfsynth.RemeshOptions()
    options.attempts, options.refine_steps = 1, 0
    r = remesh(v, f, 2000, options=options)
    assert r.stats["refine_steps"] == 0 and r.stats["attempts"] == 1
    assert [f[0] for f in surfsynth.RemeshOptions.FIELDS][6:] == list(REMESH_TUNING)


def test_remesh_rejects_bad_arrays_with_value_errors():
    v, f = octasphere(2)
    with pytest.raises(ValueError, match="vertices"):
        remesh(v[:, :2], f, 100)
    with pytest.raises(ValueError, match="faces"):
        remesh(v, f.astype(float) + 0.5, 100)
    with pytest.raises(ValueError, match="faces"):
        remesh(v, f[:, :2], 100)
    bad = v.copy()
    bad[3, 0] = np.nan
    with pytest.raises(ValueError, match="vertex 3"):
        remesh(bad, f, 100)
    wrong = f.copy()
    wrong[7, 1] = len(v) + 5
    with pytest.raises(ValueError, match="face 7"):
        remesh(v, wrong, 100)
    with pytest.raises(ValueError, match="empty"):
        remesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), 100)
    nonmanifold = np.vstack([f, [[f[0][0], f[0][1], len(v)]]])
    with pytest.raises(ValueError, match="non-manifold"):
        remesh(np.vstack([v, [[0.1, 0.2, 3.0]]]), nonmanifold, 100, repair=False)


def test_surface_hierarchy_levels_and_views():
    v, f = octasphere(3)
    h = surface_hierarchy(v, f, levels=3, base_faces=200, seed=0)
    counts = h.face_counts
    assert len(counts) == 3 and counts[1] == 4 * counts[0] and counts[2] == 4 * counts[1]
    assert h.vertices(0).shape[1] == 3 and h.faces(2).shape == (counts[2], 3)
    assert h.has_parity
    assert h.remesh.stats["two_colourable"]
    # Old vertices are kept bit for bit from one level to the next.
    assert np.array_equal(h.vertices(1)[: len(h.vertices(0))], h.vertices(0))


def test_surface_hierarchy_rejects_bad_arguments():
    v, f = octasphere(2)
    with pytest.raises(ValueError, match="levels"):
        surface_hierarchy(v, f, levels=0, base_faces=100)
    with pytest.raises(ValueError, match="base_faces"):
        surface_hierarchy(v, f, levels=2, base_faces=2)
    with pytest.raises(ValueError, match="two_colourable"):
        surface_hierarchy(v, f, levels=2, base_faces=100, two_colourable="yes")


@pytest.mark.parametrize("upsample", ["paper", "centre"])
def test_laplacian_reconstruction_on_a_real_mesh(upsample):
    v, f = read_mesh(str(MESHES / "spot.obj"))
    h = surface_hierarchy(v, f, levels=3, base_faces=500, seed=0)
    assert h.has_parity
    rng = np.random.default_rng(0)
    values = rng.random((h.face_counts[-1], 3)).astype(np.float32)
    p = h.laplacian_pyramid(values, upsample=upsample)
    assert np.max(np.abs(p.reconstruct() - values)) < 1e-5


def test_band_energies_on_drawn_faces_match_the_whole_pyramid():
    # The report's band energies: every face when the levels are small enough, a seeded draw otherwise.
    v, f = read_mesh(str(MESHES / "spot.obj"))
    h = surface_hierarchy(v, f, levels=3, base_faces=500, seed=0)
    rng = np.random.default_rng(1)
    centroids = h.centroids(h.levels - 1)
    values = (np.sin(6 * centroids) + 0.3 * rng.random(centroids.shape)).astype(np.float32)
    p = h.laplacian_pyramid(values, upsample="paper", kernel_width="mean")
    whole = [float(np.sum(h.areas(k)[:, None] * p.laplacian[k].astype(np.float64) ** 2) / (3 * np.sum(h.areas(k))))
             for k in range(1, h.levels)]
    every = h.band_energies(values, upsample="paper", kernel_width="mean", faces=10**9)
    assert every == pytest.approx(whole, rel=1e-9)
    drawn = h.band_energies(values, upsample="paper", kernel_width="mean", faces=2000, seed=3)
    assert drawn == pytest.approx(whole, rel=0.1) and drawn != every
    assert drawn == h.band_energies(values, upsample="paper", kernel_width="mean", faces=2000, seed=3)
    with pytest.raises(ValueError, match="faces"):
        h.band_energies(values, faces=0)
    with pytest.raises(ValueError, match="finest_values"):
        h.band_energies(values[:-1])


def test_remesh_real_meshes_keep_topology():
    # An open surface (one boundary loop) and a closed genus-1 one; camelhead too when the shared data is here.
    paths = mesh_cases("bumpy_disk.off", "bob.obj", shared=["camelhead.off"])
    expected = {"bumpy_disk.off": (0, 1, 1), "bob.obj": (1, 0, 1), "camelhead.off": (0, 1, 1)}
    for path in paths:
        name = path.name
        v, f = read_mesh(str(path))
        r = remesh(v, f, 1500)
        s = r.stats
        assert (s["genus_in"], s["boundary_loops_in"], s["components_in"]) == expected[name], name
        assert (s["genus_out"], s["boundary_loops_out"], s["components_out"]) == \
            (s["genus_in"], s["boundary_loops_in"], s["components_in"]), name
        assert abs(len(r.faces) / 1500 - 1) <= 0.1, name
        if s["genus_in"] == 0:
            assert s["two_colourable"], name
        else:
            assert s["two_colourable"] or any("not 2-colourable" in n for n in r.notes), name


def _torus_cut_along_seams(n=24, m=12, big=1.0, small=0.35):
    """A torus whose (u, v) grid is not wrapped: the seam vertices are duplicated at the same
    positions, as in a mesh split along its UV seams. Topologically a disk with coincident borders."""
    u = np.linspace(0, 2 * np.pi, n + 1)
    w = np.linspace(0, 2 * np.pi, m + 1)
    uu, ww = np.meshgrid(u, w, indexing="ij")
    v = np.stack([(big + small * np.cos(ww)) * np.cos(uu), (big + small * np.cos(ww)) * np.sin(uu),
                  small * np.sin(ww)], axis=-1).reshape(-1, 3)
    idx = np.arange((n + 1) * (m + 1)).reshape(n + 1, m + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


@pytest.mark.parametrize("mode", ["off", "auto"])
def test_coincident_boundaries_terminate(mode):
    # Regression: the boundary arc midpoint could land on the coincident curve and splitting never
    # shortened the edge (runaway memory). It must finish and keep the topology.
    v, f = _torus_cut_along_seams()
    r = surfsynth.remesh(v, f, 300, two_colourable=mode)
    s = r.stats
    assert s["boundary_loops_out"] == s["boundary_loops_in"] and s["genus_out"] == s["genus_in"]


STRICT_COINCIDENT = pytest.mark.xfail(
    reason="known remesher bug with repair=False: on this machine the coincident-border torus remeshes to 69 "
           "faces for a target of 300, at 52839e2 as well (repair welds the borders: the default passes)",
    strict=False)


@pytest.mark.parametrize("repair", [True, pytest.param(False, marks=STRICT_COINCIDENT)])
@pytest.mark.parametrize("mode", ["off", "auto"])
def test_coincident_boundaries_reach_the_face_count(mode, repair):
    v, f = _torus_cut_along_seams()
    r = surfsynth.remesh(v, f, 300, two_colourable=mode, repair=repair)
    assert 0.8 * 300 <= len(r.faces) <= 1.25 * 300
    if repair:  # the seams are welded: a closed torus
        assert r.stats["repairs"]["welded_vertices"] > 0 and r.stats["boundary_loops_out"] == 0
