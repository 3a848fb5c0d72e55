"""Progress reports: synthesize(), bake_texture() and bake_material() call progress(stage, done, total)
on the caller's thread; returning False cancels the run (surfsynth.Cancelled, nothing half-made is
returned)."""
from __future__ import annotations

from . import _core


class Stage(str):
    """What is being done, as structured values: ``name`` ("remesh", "analysis", "expand", "sampling",
    "bake: closest points", "bake: rasterise", ...), ``level`` (the pyramid level k during the
    coarse-to-fine loop, else None) and ``levels`` (K, else None). As a str it reads as people do:
    "level 1/3: sampling", or the name alone."""

    __slots__ = ("name", "level", "levels")

    def __new__(cls, name, level=None, levels=None):
        text = name if level is None else f"level {level}/{levels - 1}: {name}"
        stage = super().__new__(cls, text)
        stage.name, stage.level, stage.levels = name, level, levels
        return stage

    def __reduce__(self):
        return Stage, (self.name, self.level, self.levels)

    def fraction(self, done, total):
        """How far a run is, 0..1, from this stage's (done, total): the levels weigh 4^k (their face
        counts) after a small share for remeshing and analysis; a bake's closest-point pass counts alone."""
        part = done / total if total > 0 else 0.0
        if self.name.startswith("bake"):
            return part if self.name == "bake: closest points" else 0.0
        if self.level is None:
            return (0.0 if self.name == "remesh" else PREFIX_SHARE / 2) + PREFIX_SHARE / 2 * part
        weights = [4 ** k for k in range(self.levels)]
        step = part if self.name == "sampling" else 0.0
        levels_done = (sum(weights[:self.level]) + weights[self.level] * step) / sum(weights)
        return PREFIX_SHARE + (1.0 - PREFIX_SHARE) * levels_done


PREFIX_SHARE = 0.08  # of a synthesis's progress: remeshing and analysis, before the levels


def native_progress(progress):
    """The callback the native core calls, (name, level, levels, done, total), as progress(Stage, done,
    total); None stays None. (level and levels are None outside the levels.)"""
    if progress is None:
        return None
    return lambda name, level, levels, done, total: progress(Stage(name, level, levels), done, total)


def report(progress, stage, done, total):
    """Calls progress(Stage(stage), done, total) when given; raises Cancelled when it returns False."""
    if progress is not None and progress(stage if isinstance(stage, Stage) else Stage(stage), done, total) is False:
        raise _core.Cancelled("surfsynth: cancelled by the progress callback")
