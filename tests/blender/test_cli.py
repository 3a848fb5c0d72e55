"""scripts/synthesize.py end to end: the four files on an open and a closed mesh; bad input gives a
one-line message and exit code 2."""
import json
import os

import pytest

from conftest import ADDON_ZIP, KIND, mesh_cases, open_tube, run_cli, save_sample_png, write_grey_png, write_obj

FAST_ARGS = ["--levels", "2", "--scale", "2.2", "--max-size", "32", "--render-size", "96", "--render-samples", "4"]


@pytest.fixture(scope="module")
def sample_png(tmp_path_factory, addon):
    return save_sample_png(str(tmp_path_factory.mktemp("sample") / "sample.png"))


def check_outputs(out, baked):
    names = {"result.blend", "render.png", "report.json"} | ({"baked.png"} if baked else set())
    assert names <= set(os.listdir(out))
    for name in names:
        assert os.path.getsize(os.path.join(out, name)) > 0, name
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    assert report["faces"]["finest"] > 0 and report["faces"]["input_triangles"] > 0
    for key in ("synthesis", "attribute_write", "render", "total"):
        assert report["seconds"][key] >= 0
    assert report["parameters"]["levels"] == 2
    assert "w1" in report["metrics"]
    assert report["search"] == report["parameters"]["search"] in ("coherent", "fast", "exhaustive")
    assert 0.0 <= report["coherence"] <= 1.0
    if baked:
        assert report["bake"]["stats"]["texels_inside"] > 0
        assert report["parameters"]["bake_mode"] in ("sample", "faces")
    else:
        assert report["parameters"]["bake_mode"] is None
    return report


def test_open_mesh_file_with_bake(sample_png, tmp_path):
    mesh = write_obj(str(tmp_path / "tube.obj"), *open_tube())
    out = tmp_path / "out"
    done = run_cli(["--mesh", mesh, "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    report = check_outputs(str(out), baked=True)
    assert report["bake"]["uv_map_added"]  # an OBJ without texture coordinates gets Smart UV Project
    # the defaults: the coherent search, baked through the sample's pixels
    assert report["parameters"]["search"] == "coherent" and report["parameters"]["bake_mode"] == "sample"
    assert report["bake"]["stats"]["mode"] == "sample"
    assert "surfsynth:" in done.stderr  # progress goes to stderr


@pytest.mark.skipif(KIND != "extension", reason="an extension zip needs Blender 4.2 or later")
def test_extension_zip_installed_as_blender_installs_it(sample_png, tmp_path):
    """As a new user would: the platform's extension zip, installed by Blender (the wheel for this
    Python), textures a mesh with a bake; the four outputs are written and nothing is left installed."""
    out = tmp_path / "out"
    done = run_cli(["--primitive", "torus", "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS],
                   addon_zip=ADDON_ZIP)
    assert done.returncode == 0, done.stderr[-2000:]
    check_outputs(str(out), baked=True)
    assert sorted(os.listdir(out)) == ["baked.png", "render.png", "report.json", "result.blend"]


@pytest.mark.parametrize("mesh", mesh_cases(["bumpy_disk.off"], shared=["camelhead.off"]), ids=os.path.basename)
def test_off_mesh_with_a_boundary(mesh, sample_png, tmp_path):
    out = tmp_path / "out"
    done = run_cli(["--mesh", mesh, "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    check_outputs(str(out), baked=True)


def test_closed_primitive_with_bake(sample_png, tmp_path):
    """The exact search, baked as flat face colours."""
    out = tmp_path / "out"
    done = run_cli(["--primitive", "sphere", "--sample", sample_png, "--bake", "64", "--search", "fast",
                    "--bake-mode", "faces", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    report = check_outputs(str(out), baked=True)
    assert report["parameters"]["primitive"] == "sphere" and not report["bake"]["uv_map_added"]
    assert report["faces"]["finest"] == report["faces"]["per_level"][-1]
    assert report["search"] == "fast" and report["parameters"]["bake_mode"] == "faces"
    assert report["bake"]["stats"].get("mode", "faces") == "faces"  # the flat per-face bake


def test_grey_sample_bakes(tmp_path):
    out = tmp_path / "out"
    grey = write_grey_png(str(tmp_path / "grey.png"))
    done = run_cli(["--primitive", "torus", "--sample", grey, "--bake", "64", "--no-metrics", "--out", str(out),
                    *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    with open(out / "report.json") as f:
        report = json.load(f)
    assert report["bake"]["stats"]["mode"] == "sample" and report["bake"]["stats"]["texels_inside"] > 0
    assert os.path.getsize(out / "baked.png") > 0


def test_without_bake_there_is_no_baked_png(sample_png, tmp_path):
    """Also: without --max-size the sample size is the search's default (128 px for the exact searches)."""
    out = tmp_path / "out"
    args = [a for a in FAST_ARGS if a not in ("--max-size", "32")]
    done = run_cli(["--primitive", "torus", "--sample", sample_png, "--no-metrics", "--search", "exhaustive",
                    "--out", str(out), *args])
    assert done.returncode == 0, done.stderr[-2000:]
    assert set(os.listdir(out)) == {"result.blend", "render.png", "report.json"}
    with open(out / "report.json") as f:
        report = json.load(f)
    assert report["search"] == "exhaustive" and report["parameters"]["max_size"] == 128


@pytest.mark.parametrize("args, message", [
    (["--sample", "SAMPLE", "--out", "OUT"], "one of the arguments --mesh --primitive is required"),
    (["--primitive", "cube", "--sample", "SAMPLE", "--out", "OUT"], "invalid choice"),
    (["--mesh", "/no/such/mesh.obj", "--sample", "SAMPLE", "--out", "OUT"], "no such file"),
    (["--primitive", "monkey", "--sample", "/no/such.png", "--out", "OUT"], "no such file"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "99"], "--levels must be"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "4"], "too small"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "two"], "invalid int"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--search", "greedy"], "invalid choice"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--bake-mode", "faces"], "needs --bake"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--bake", "64", "--bake-mode", "pixels"],
     "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(sample_png, tmp_path, args, message):
    args = [sample_png if a == "SAMPLE" else str(tmp_path / "out") if a == "OUT" else a for a in args]
    done = run_cli(args + ["--max-size", "32"])
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    errors = [line for line in done.stderr.splitlines() if line.startswith("synthesize.py: error:")]
    assert len(errors) == 1 and message in errors[0], done.stderr[-2000:]
    assert "Traceback" not in done.stderr + done.stdout


def test_help(addon):
    done = run_cli(["--help"])
    assert done.returncode == 0 and "--primitive" in done.stdout and "--bake" in done.stdout
    assert "--search" in done.stdout and "--bake-mode" in done.stdout
