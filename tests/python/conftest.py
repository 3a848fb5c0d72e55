"""pytest setup: import surfsynth from the build tree and the helpers of tests/support; the test data shipped in tests/data (SOURCES.md) and,
when it is there, the larger shared data set (../shared/data or SURFSYNTH_SHARED_DATA), which no test needs."""
import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_PYTHON = pathlib.Path(os.environ.get("SURFSYNTH_PYTHONPATH", ROOT / "build" / "python"))
sys.path.insert(0, str(BUILD_PYTHON))
sys.path.insert(0, str(ROOT / "tests" / "support"))  # procedural meshes, mesh files, messy inputs
SHARED_DATA = pathlib.Path(os.environ.get("SURFSYNTH_SHARED_DATA", ROOT.parent / "shared" / "data"))


TEST_DATA = ROOT / "tests" / "data"
MESHES = TEST_DATA / "meshes"
MATERIALS = TEST_DATA / "materials"


def shared_textures():
    folder = SHARED_DATA / "textures"
    return sorted(folder.glob("*.png")) if folder.is_dir() else []


def shared_meshes():
    folder = SHARED_DATA / "meshes"
    return sorted(p for p in folder.glob("*") if p.suffix in (".obj", ".off")) if folder.is_dir() else []


def data_textures():
    """The shipped textures, then the shared ones when present."""
    return sorted((TEST_DATA / "textures").glob("*.png")) + shared_textures()


def mesh_cases(*shipped, shared=()):
    """Paths of the shipped meshes named, then of those shared meshes named that are present."""
    paths = [MESHES / name for name in shipped]
    for p in paths:
        assert p.is_file(), f"{p} is missing: tests/data is part of the repository"
    return paths + [SHARED_DATA / "meshes" / name for name in shared if (SHARED_DATA / "meshes" / name).is_file()]


@pytest.fixture
def rng():
    import numpy as np

    return np.random.default_rng(1234)
