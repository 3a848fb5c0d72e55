"""surfsynth: isotropic texture synthesis on subdivision surfaces from one sample image.

The method of Castellanos, Sirl-Moore and Williams (see docs/design.md): both the sample and the surface
become hierarchies of triangulations (four children per face) with Gaussian and Laplacian pyramids
over them; synthesis runs coarse to fine. This package is a thin, validating layer over the native
core ``surfsynth._core``.
"""
from . import _core
from . import limits
from .analysis import AnalysisPyramid, GridPyramid, analysis_pyramid, prepared_sample_size
from .bake import BAKE_MODES, BakeResult, bake, bake_material, bake_texture
from .estimate import estimate
from .hierarchy import HierarchyView, PyramidView
from .image_io import ImageFile, image_size, read_image, write_png
from .material import Appearance, Material, find_material_maps, load_material
from .progress import Stage
from .surface import RemeshOptions, RemeshResult, RepairResult, remesh, repair_mesh, surface_hierarchy, zip_seams
from .synthesis import (Cancelled, SynthesisOptions, SynthesisResult, base_faces_for_scale, plan, scale_for_sample_width,
                        synthesis_options, synthesize, synthesize_on_hierarchy, synthesize_plane)
from . import metrics

__version__ = _core.__version__

__all__ = [
    "BAKE_MODES",
    "AnalysisPyramid",
    "Appearance",
    "ImageFile",
    "Material",
    "GridPyramid",
    "HierarchyView",
    "PyramidView",
    "BakeResult",
    "Cancelled",
    "RemeshOptions",
    "RemeshResult",
    "RepairResult",
    "Stage",
    "SynthesisResult",
    "analysis_pyramid",
    "limits",
    "plan",
    "prepared_sample_size",
    "scale_for_sample_width",
    "bake",
    "bake_material",
    "bake_texture",
    "find_material_maps",
    "image_size",
    "load_material",
    "read_image",
    "write_png",
    "estimate",
    "base_faces_for_scale",
    "metrics",
    "remesh",
    "repair_mesh",
    "zip_seams",
    "surface_hierarchy",
    "SynthesisOptions",
    "synthesis_options",
    "synthesize",
    "synthesize_on_hierarchy",
    "synthesize_plane",
    "__version__",
]
