"""scripts/synthesize.py end to end: the four files on an open and a closed mesh; bad input gives a
one-line message and exit code 2."""
import json
import os

import pytest

from conftest import SHARED_MESHES, open_tube, run_cli, save_sample_png, write_obj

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
    if baked:
        assert report["bake"]["stats"]["texels_inside"] > 0
    return report


def test_open_mesh_file_with_bake(sample_png, tmp_path):
    mesh = write_obj(str(tmp_path / "tube.obj"), *open_tube())
    out = tmp_path / "out"
    done = run_cli(["--mesh", mesh, "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    report = check_outputs(str(out), baked=True)
    assert report["bake"]["uv_map_added"]  # an OBJ without texture coordinates gets Smart UV Project
    assert "surfsynth:" in done.stderr  # progress goes to stderr


@pytest.mark.skipif(not os.path.isfile(os.path.join(SHARED_MESHES, "camelhead.off")),
                    reason="../shared/data/meshes/camelhead.off is not here")
def test_shared_off_mesh_with_a_boundary(sample_png, tmp_path):
    out = tmp_path / "out"
    mesh = os.path.join(SHARED_MESHES, "camelhead.off")
    done = run_cli(["--mesh", mesh, "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    check_outputs(str(out), baked=True)


def test_closed_primitive_with_bake(sample_png, tmp_path):
    out = tmp_path / "out"
    done = run_cli(["--primitive", "sphere", "--sample", sample_png, "--bake", "64", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    report = check_outputs(str(out), baked=True)
    assert report["parameters"]["primitive"] == "sphere" and not report["bake"]["uv_map_added"]
    assert report["faces"]["finest"] == report["faces"]["per_level"][-1]


def test_without_bake_there_is_no_baked_png(sample_png, tmp_path):
    out = tmp_path / "out"
    done = run_cli(["--primitive", "torus", "--sample", sample_png, "--no-metrics", "--out", str(out), *FAST_ARGS])
    assert done.returncode == 0, done.stderr[-2000:]
    assert set(os.listdir(out)) == {"result.blend", "render.png", "report.json"}


@pytest.mark.parametrize("args, message", [
    (["--sample", "SAMPLE", "--out", "OUT"], "one of the arguments --mesh --primitive is required"),
    (["--primitive", "cube", "--sample", "SAMPLE", "--out", "OUT"], "invalid choice"),
    (["--mesh", "/no/such/mesh.obj", "--sample", "SAMPLE", "--out", "OUT"], "no such file"),
    (["--primitive", "monkey", "--sample", "/no/such.png", "--out", "OUT"], "no such file"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "99"], "--levels must be"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "4"], "too small"),
    (["--primitive", "monkey", "--sample", "SAMPLE", "--out", "OUT", "--levels", "two"], "invalid int"),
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
