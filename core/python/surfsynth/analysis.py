"""The analysis side: a sample image as two triangular-grid pyramids (0 and 90 degrees), §4.6."""
from __future__ import annotations

from . import _core
from ._validate import as_image, check_choice, check_int, check_levels
from .hierarchy import UPSAMPLE_MODES, HierarchyView
from .limits import DEFAULT_LEVELS, DEFAULT_SEARCH, default_max_size



class GridPyramid:
    """One analysis grid: its hierarchy and the Gaussian and Laplacian pyramids of the sample on it."""

    def __init__(self, native, grid, hierarchy):
        self._native = native
        self._grid = grid
        self.rotation_deg = 90 * grid
        self.hierarchy = hierarchy
        levels = hierarchy.levels
        self.gaussian = [native.gaussian(grid, k) for k in range(levels)]
        self.laplacian = [native.laplacian(grid, k) for k in range(levels)]

    @property
    def face_counts(self):
        return self.hierarchy.face_counts

    # Per-level geometry, shared by both grids (the rotation is applied to the image, not the lattice).
    def centroids(self, k):
        return self.hierarchy.centroids(k)

    def children(self, k):
        return self.hierarchy.children(k)

    def parity(self, k):
        return self.hierarchy.parity(k)

    def neighbourhoods(self, k):
        return self.hierarchy.neighbourhoods(k)

    def eligible(self, k):
        return self.hierarchy.eligible(k)

    def reconstruct(self):
        """The finest level rebuilt from gaussian[0] and the Laplacian levels."""
        return self._native.reconstruct(self._grid)


class AnalysisPyramid:
    """Both analysis grids of a sample. ``grids[0]`` holds the sample, ``grids[1]`` the sample
    rotated by 90 degrees; ``notes`` says what was done to the image to make it a valid sample."""

    def __init__(self, native):
        self._native = native
        self.size = native.size
        self.upsample = native.upsample
        self.notes = list(native.notes)
        self.hierarchy = HierarchyView(native.hierarchy)
        self.grids = (GridPyramid(native, 0, self.hierarchy), GridPyramid(native, 1, self.hierarchy))

    @property
    def levels(self):
        return self.hierarchy.levels

    @property
    def native(self):
        return self._native


def analysis_pyramid(image, levels=DEFAULT_LEVELS, max_size=None, upsample="paper"):
    """Builds the analysis pyramids of a sample image.

    image: H x W x C numpy array (uint8, uint16 or float; C = 1, 2, 3 or 4; a 2-D array is grey)
        or an image file path. Non-square images are centre-cropped, images larger than
        ``max_size`` downscaled, and the side cropped to a multiple of 2^(levels-1); ``notes`` says so.
    levels: K, the number of pyramid levels (1..surfsynth.limits.MAX_LEVELS).
    max_size: the largest sample side kept (0 keeps any size); None: the side synthesize() keeps for
        its default search (surfsynth.limits.default_max_size(DEFAULT_SEARCH)), so that the pyramid is the
        one a default synthesis analyses (before any face budget).
    upsample: "paper" (white faces inherit, §4.4) or "centre" (only centre children inherit).
    """
    levels = check_levels(levels)
    max_size = check_int("max_size", default_max_size(DEFAULT_SEARCH) if max_size is None else max_size, 0)
    check_choice("upsample", upsample, UPSAMPLE_MODES)
    pixels = as_image(image)
    return AnalysisPyramid(_core.analysis_pyramid(pixels, levels, max_size, upsample))


def prepared_sample_size(height, width, levels=DEFAULT_LEVELS, max_size=None):
    """The side m of the square sample a height x width image becomes for `levels` levels: centre-cropped,
    downscaled to max_size (None: the default search's, 0: any size) and cut to a multiple of 2^(levels-1)."""
    levels = check_levels(levels)
    max_size = check_int("max_size", default_max_size(DEFAULT_SEARCH) if max_size is None else max_size, 0)
    return _core.prepared_sample_size(check_int("height", height, 0), check_int("width", width, 0), levels, max_size)
