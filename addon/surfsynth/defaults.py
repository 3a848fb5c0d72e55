"""The add-on's defaults and limits, read from the native core (`surfsynth.limits` and the core's
signatures) so that they live in one place.
"""
import inspect

from .core_loader import load_core

core = load_core()


def _parameter_defaults(function):
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def core_defaults():
    """Defaults of every setting the add-on exposes: limits and option defaults from core.limits (which
    the native core owns; the synthesis options' from their field table, SynthesisOptions.FIELDS), the
    other choices' defaults from the core's signatures. The core's max_size=None means "the default for
    the search": the add-on's Sample Size starts at the default search's."""
    limits = core.limits
    synthesize = _parameter_defaults(core.synthesize)
    bake = _parameter_defaults(core.bake_texture)
    return {
        "levels": limits.DEFAULT_LEVELS,
        "max_levels": limits.MAX_LEVELS,
        "scale": limits.DEFAULT_SCALE,
        "seed": limits.DEFAULT_SEED,
        "sampling": limits.DEFAULT_SAMPLING,
        "sampling_modes": tuple(core.synthesis.SAMPLING_MODES),
        "search": limits.DEFAULT_SEARCH,
        "search_modes": tuple(core.synthesis.SEARCH_MODES),
        "max_size": limits.default_max_size(limits.DEFAULT_SEARCH),
        "height_weight": limits.DEFAULT_HEIGHT_WEIGHT,
        "max_height_weight": limits.MAX_HEIGHT_WEIGHT,
        "features": synthesize["features"],
        "feature_angle": limits.DEFAULT_FEATURE_ANGLE,
        "bake_size": limits.DEFAULT_BAKE_SIZE,
        "bake_margin": limits.DEFAULT_BAKE_MARGIN,
        "max_bake_size": limits.MAX_BAKE_SIZE,
        "max_bake_margin": limits.MAX_BAKE_MARGIN,
        "bake_mode": bake["mode"],
        "bake_modes": tuple(core.BAKE_MODES),
    }


def default_max_size_for(search):
    """The core's sample side for `search` when max_size is not given (1024 px for the coherent search,
    128 for the exact ones)."""
    return int(core.limits.default_max_size(search))


def core_version():
    return core.__version__
