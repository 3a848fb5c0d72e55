"""The limits and defaults of surfsynth, in one place.

The values come from the native core (core/include/surfsynth/base/limits.hpp and the C++ options structs),
which checks them too; the package's signatures, its validation, the Blender add-on's properties and the
docs read them here. The few that only the Python layer uses (a material's height weight) are defined
below, once.
"""
from __future__ import annotations

from . import _core

_native = _core.limits

MAX_LEVELS = _native.MAX_LEVELS                  # pyramid levels K: 1..MAX_LEVELS
DEFAULT_LEVELS = _native.DEFAULT_LEVELS          # the paper's 4
MIN_BASE_FACES = _native.MIN_BASE_FACES          # faces of the base G0 asked for directly
MIN_SCALED_BASE_FACES = _native.MIN_SCALED_BASE_FACES  # the smallest base a scale may imply
MAX_REMESH_FACES = _native.MAX_REMESH_FACES      # remesh(target_faces=...)
MAX_FINEST_FACES = _native.MAX_FINEST_FACES      # finest faces of a hierarchy or a synthesis
MAX_SEED = _native.MAX_SEED                      # seeds are 0..2^64-1
MAX_THREADS = _native.MAX_THREADS
MAX_BAKE_SIZE = _native.MAX_BAKE_SIZE            # bake size: 1..MAX_BAKE_SIZE texels a side
MAX_BAKE_MARGIN = _native.MAX_BAKE_MARGIN
DEFAULT_SCALE = _native.DEFAULT_SCALE            # copies of the sample across the bounding-box diagonal
EXACT_MAX_SAMPLE_SIZE = _native.EXACT_MAX_SAMPLE_SIZE        # sample side kept by "fast" and "exhaustive"
COHERENT_MAX_SAMPLE_SIZE = _native.COHERENT_MAX_SAMPLE_SIZE  # and by "coherent"
COHERENT_FACE_BUDGET = _native.COHERENT_FACE_BUDGET
DEFAULT_FEATURE_ANGLE = _native.DEFAULT_FEATURE_ANGLE  # degrees between face normals
DEFAULT_BAKE_SIZE = _native.DEFAULT_BAKE_SIZE
DEFAULT_BAKE_MARGIN = _native.DEFAULT_BAKE_MARGIN
DEFAULT_SEAM_BAND = _native.DEFAULT_SEAM_BAND
REMESH_TUNING = _core.REMESH_TUNING  # remesh(tuning=...): knob -> (type, lowest, highest), the core's table

# The synthesis options' defaults and ranges, from the core's field table (synthesis_options.hpp):
# DEFAULT_<NAME> for every option (DEFAULT_SEARCH, DEFAULT_COHERENCE_K, ...) and MAX_<NAME> for every
# number not above (MAX_COHERENCE_K, MAX_PASSES, ...), so that a new option is here without an edit.
for _name, _kind, _lowest, _highest, _choices, _default, _doc, _open in _core.SynthesisOptions.FIELDS:
    globals()["DEFAULT_" + _name.upper()] = _default
    if _kind in ("int", "float") and "MAX_" + _name.upper() not in globals():
        globals()["MAX_" + _name.upper()] = int(_highest) if _kind == "int" else _highest
del _name, _kind, _lowest, _highest, _choices, _default, _doc, _open

# Python only: a material's appearance (base colour + height) is assembled by surfsynth.material.
# The height channel's weight relative to an average base colour channel's, in standard deviations.
# Measured with scripts/measure/compare_material.py (two materials, seeds 1 and 2): at 1.5 every baked map
# scores within 1.2x of base colour over its floor; at 1 the rock's height NN7r and at 2 its roughness
# W1 fall outside, and base colour itself is the same at 1-2.
DEFAULT_HEIGHT_WEIGHT = 1.5
MAX_HEIGHT_WEIGHT = 100.0  # height alone decides long before this


def default_max_size(search):
    """The sample side a search keeps when max_size is not given."""
    return COHERENT_MAX_SAMPLE_SIZE if search == "coherent" else EXACT_MAX_SAMPLE_SIZE


def as_dict():
    """Every limit and default above, by name (for the add-on and the docs)."""
    return {name: value for name, value in globals().items() if name.isupper()}
