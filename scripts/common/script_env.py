"""What the scripts under scripts/<kind>/ import, put on sys.path once: the helpers of scripts/common,
the test support modules of tests/support (procedural meshes, mesh files, messy inputs) and the built
surfsynth package ($SURFSYNTH_PYTHONPATH, else build/python). A script reaches it with

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "common"))
    import script_env  # noqa: E402,F401
"""
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_PYTHON = os.environ.get("SURFSYNTH_PYTHONPATH") or str(ROOT / "build" / "python")

for folder in (BUILD_PYTHON, str(ROOT / "tests" / "support"), str(ROOT / "scripts" / "common")):
    if folder not in sys.path:
        sys.path.insert(0, folder)
