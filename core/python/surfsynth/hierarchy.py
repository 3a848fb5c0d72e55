"""Python views of the native hierarchy and of pyramids over it (the same on both sides)."""
from __future__ import annotations

from . import _core
from ._validate import as_face_values, check_choice

UPSAMPLE_MODES = ("paper", "centre")
KERNEL_WIDTHS = ("largest", "mean")  # which adjacent-centroid distance is sigma (convolution.hpp)


class PyramidView:
    """Gaussian and Laplacian pyramids of one set of finest-level values.

    ``gaussian[k]`` and ``laplacian[k]`` are (F_k, 3) float32 arrays, k = 0 coarsest;
    ``laplacian[0]`` is None (level 0 keeps the residual lowpass ``gaussian[0]``)."""

    def __init__(self, native):
        self._native = native
        self.gaussian = native.gaussian
        self.laplacian = native.laplacian
        self.upsample = native.upsample

    @property
    def face_counts(self):
        return [len(g) for g in self.gaussian]

    def reconstruct(self):
        """The finest level rebuilt from gaussian[0] and the Laplacian levels (inverse transform)."""
        return self._native.reconstruct()


class HierarchyView:
    """A hierarchy of triangulations: per level k, faces with four children each (centre child,
    then the corner children at the face's vertices v0, v1, v2) and a black/white colouring."""

    def __init__(self, native):
        self._native = native

    @property
    def native(self):
        return self._native

    @property
    def face_counts(self):
        return list(self._native.face_counts)

    @property
    def levels(self):
        return self._native.level_count

    @property
    def has_parity(self):
        """True when every level carries its black/white 2-colouring (the paper's upsampling applies)."""
        return self._native.has_parity

    def _k(self, k):
        if not -self.levels <= k < self.levels:
            raise IndexError(f"level {k} out of range for {self.levels} levels")
        return k % self.levels

    def vertices(self, k):
        """(V_k, 3) float64 vertex positions of level k."""
        return self._native.vertices(self._k(k))

    def faces(self, k):
        """(F_k, 3) int32 vertex indices of level k, counter-clockwise seen from outside."""
        return self._native.faces(self._k(k))

    def centroids(self, k):
        return self._native.centroids(self._k(k))

    def areas(self, k):
        return self._native.areas(self._k(k))

    def parents(self, k):
        """(F_k,) int32 parent face at level k-1 (-1 at level 0)."""
        return self._native.parents(self._k(k))

    def children(self, k):
        """(F_k, 4) int32 children at level k+1 (centre, corner@v0, @v1, @v2); None at the finest."""
        return self._native.children(self._k(k))

    def parity(self, k):
        """(F_k,) uint8 parity of each face in the 2-colouring (0 white, 1 black), or None when the level
        has none."""
        return self._native.parity(self._k(k))

    def crease_edges(self, k):
        """(E, 2) int32 vertex pairs of level k's crease edges (its feature lines), each once."""
        return self._native.crease_edges(self._k(k))

    def corner_vertices(self, k):
        """(V,) uint8, 1 at level k's feature corners; None without creases."""
        return self._native.corner_vertices(self._k(k))

    def neighbourhoods(self, k, size=None):
        """(F_k, 3p) int32 ordered neighbourhoods (12 at level 0, 36 above); -1 where a walk left the mesh."""
        return self._native.neighbourhoods(self._k(k), 0 if size is None else size)

    def eligible(self, k):
        """(F_k,) bool: neighbourhood complete and touching no boundary (analysis candidates)."""
        return self._native.eligible(self._k(k))

    def sigma(self, k):
        """The Gaussian's sigma at level k: the largest centroid distance of edge-adjacent faces."""
        return self._native.sigma(self._k(k))

    def check(self):
        """List of violated structural invariants; empty when the hierarchy is sound."""
        return list(self._native.check())

    def laplacian_pyramid(self, finest_values, upsample="paper", kernel_width="largest"):
        """Gaussian and Laplacian pyramids of (F_finest, 3) values over this hierarchy. kernel_width:
        "largest" (the paper's sigma, as synthesis and analysis use) or "mean" (sigma the mean centroid
        distance of adjacent faces: as wide relative to the faces as the lattice's kernels, which it
        reproduces on the lattice; for measuring bands)."""
        check_choice("upsample", upsample, UPSAMPLE_MODES)
        check_choice("kernel_width", kernel_width, KERNEL_WIDTHS)
        if upsample == "paper" and not self.has_parity:
            raise ValueError("upsample='paper' needs a 2-coloured hierarchy; this one is not: use 'centre'")
        values = as_face_values(finest_values, self.face_counts[-1], "finest_values")
        return PyramidView(_core.laplacian_pyramid(self._native, values, upsample, kernel_width))

    def band_energies(self, finest_values, upsample="paper", kernel_width="largest", faces=20_000, seed=0):
        """Per level k >= 1, the area-weighted mean squared Laplacian (per channel) of the pyramid of
        finest_values, estimated over at most `faces` faces of each level drawn at random (seeded; exact
        when a level has no more). Costs a fraction of laplacian_pyramid(): kernel rows are built only
        where they are read."""
        check_choice("upsample", upsample, UPSAMPLE_MODES)
        check_choice("kernel_width", kernel_width, KERNEL_WIDTHS)
        if upsample == "paper" and not self.has_parity:
            raise ValueError("upsample='paper' needs a 2-coloured hierarchy; this one is not: use 'centre'")
        if int(faces) < 1:
            raise ValueError(f"faces must be at least 1, got {faces}")
        values = as_face_values(finest_values, self.face_counts[-1], "finest_values")
        return list(_core.band_energies(self._native, values, upsample, kernel_width, int(faces), int(seed)))
