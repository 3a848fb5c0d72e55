"""pytest setup: import surfsynth from the build tree and find the optional shared test data."""
import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_PYTHON = pathlib.Path(os.environ.get("SURFSYNTH_PYTHONPATH", ROOT / "build" / "python"))
sys.path.insert(0, str(BUILD_PYTHON))
SHARED_DATA = pathlib.Path(os.environ.get("SURFSYNTH_SHARED_DATA", ROOT.parent / "shared" / "data"))


def shared_textures():
    folder = SHARED_DATA / "textures"
    return sorted(folder.glob("*.png")) if folder.is_dir() else []


def shared_meshes():
    folder = SHARED_DATA / "meshes"
    return sorted(p for p in folder.glob("*") if p.suffix in (".obj", ".off")) if folder.is_dir() else []


@pytest.fixture
def rng():
    import numpy as np

    return np.random.default_rng(1234)
