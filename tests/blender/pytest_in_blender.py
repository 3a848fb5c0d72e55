"""Runs pytest inside Blender: blender -b --factory-startup --python pytest_in_blender.py -- ARGS."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
arguments = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
sys.exit(pytest.main(arguments))
