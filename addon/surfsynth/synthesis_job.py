"""A run: `SynthesisJob` copies everything a run needs out of Blender on the main thread; `synthesize`,
`bake` and `metrics` touch no bpy data and run on the operator's worker thread; `estimate` is the
panel's forecast.
"""
import math

import bpy
import numpy as np

from .core_loader import load_core
from .mesh_reading import evaluated_triangles, original_triangles
from .samples import read_sample

core = load_core()


_estimate_cache = {}


def estimate(obj, settings, dimensions):
    """The core's forecast of the run the settings imply: {'finest_faces', 'base_faces', 'seconds',
    'megabytes', 'sample_size'} (surfsynth.plan: the sizes synthesize would choose, face budget included). Uses the original mesh (not the evaluated one), so it
    is approximate when modifiers change the area a lot. dimensions: the sample's (width, height)
    (sample_dimensions). The sample side is the one the run gets (settings.max_size, as SynthesisJob
    passes it). Raises ValueError when there is nothing to estimate."""
    mesh = obj.data
    width, height = dimensions
    key = (obj.name, mesh.name, len(mesh.vertices), len(mesh.polygons), tuple(map(tuple, obj.matrix_world)),
           settings.levels, round(settings.scale, 6), round(settings.sample_width, 6), width, height,
           settings.max_size, settings.search)
    cached = _estimate_cache.get(key)
    if cached is not None:
        return cached
    if width == 0 or height == 0:
        raise ValueError("the sample image has no pixels")
    if len(mesh.polygons) == 0:
        raise ValueError("the mesh has no faces")
    vertices, faces = original_triangles(obj)
    levels = settings.levels
    sample_width = settings.sample_width if settings.sample_width > 0 else None
    planned = core.plan(vertices, faces, (height, width), levels=levels, max_size=settings.max_size,
                        search=settings.search, scale=None if sample_width else settings.scale,
                        sample_width=sample_width)
    forecast = {"seconds": planned["seconds"], "megabytes": planned["memory_mb"],
                "finest_faces": planned["finest_faces"], "base_faces": planned["base_faces"],
                "sample_size": planned["sample_size"]}
    if len(_estimate_cache) > 64:
        _estimate_cache.clear()
    _estimate_cache[key] = forecast
    return forecast


def synthesize(job, progress):
    """Runs the synthesis for a SynthesisJob's arrays. Worker-safe."""
    o = job.options
    density = {"sample_width": o["sample_width"]} if o["sample_width"] else {"scale": o["scale"]}
    material = {"height_weight": o["height_weight"]} if job.material is not None else {}
    features = {"features": o["features"], "feature_angle": o["feature_angle"], "feature_edges": job.feature_edges}
    # Baking: the copies are turned to the bake's texel grid, so that the bake copies whole sample pixels.
    target = job.bake_target
    aligned = {"uv_target": (target["vertices"], target["faces"], target["uvs"])} \
        if target is not None and o["search"] == "coherent" and (job.material is not None or o["bake_mode"] != "faces") \
        else {}
    return core.synthesize(job.vertices, job.faces, job.pixels, levels=o["levels"], seed=o["seed"],
                           sampling=o["sampling"], search=o["search"], max_size=o["max_size"], progress=progress,
                           **density, **material, **features, **aligned)


def bake(job, result, progress=None):
    """Bakes the result onto the job's bake target (world space on both sides) in the job's bake
    mode; a core without bake_texture bakes the per-face colours. Worker-safe."""
    target = job.bake_target
    o = job.options
    if job.material is not None:  # every map, one pass; {map name: texels}
        return core.bake_material(result, target["vertices"], target["faces"], target["uvs"],
                                  target_tangents=target.get("tangents"), target_normals=target.get("normals"),
                                  size=o["bake_size"], margin=o["bake_margin"], progress=progress)
    if hasattr(core, "bake_texture"):
        return core.bake_texture(result, target["vertices"], target["faces"], target["uvs"], size=o["bake_size"],
                                 margin=o["bake_margin"], mode=o["bake_mode"], progress=progress)
    return core.bake(result.vertices, result.faces, result.face_colors, target["vertices"], target["faces"],
                     target["uvs"], size=o["bake_size"], margin=o["bake_margin"], progress=progress)


def metrics(result):
    return core.metrics.evaluate(result)


Cancelled = core.Cancelled


Stage = core.Stage


def check_writable(obj):
    """Raises ValueError when `obj` or its mesh comes from a linked library: Bake adds a material slot
    (and maybe a UV map) to the original, which Blender does not allow on linked data."""
    library = obj.library or obj.data.library
    if library is not None:
        raise ValueError(f"{obj.name!r} is linked from the library {bpy.path.abspath(library.filepath)} and cannot "
                         f"be changed here, which Bake needs: turn off Bake, or make the object and its mesh "
                         f"local first (Object > Relations > Make Local)")


class SynthesisJob:
    """Everything a run needs, copied out of Blender on the main thread so that the worker never
    touches bpy: world-space arrays, the sample pixels and the options."""

    def __init__(self, context, obj, settings):
        self.object_name = obj.name
        if settings.bake:
            check_writable(obj)
        self.pixels = read_sample(settings, obj)  # an image's pixels or a core Material
        self.material = self.pixels if isinstance(self.pixels, core.Material) else None
        triangles = evaluated_triangles(obj, context.evaluated_depsgraph_get())
        vertices, faces = triangles["vertices"], triangles["faces"]
        if len(faces) == 0:
            raise ValueError(f"{obj.name!r} has no faces to synthesize on")
        self.input_faces = len(faces)
        self.vertices, self.faces, merged, renumbered = core.zip_seams(vertices, faces)  # split seams closed
        self.notes = [f"closed split seams: merged {merged} vertices"] if merged else []
        # The edges marked sharp or creased, in the zipped numbering (an edge the zip closed is one edge).
        # Sharp marks that are only shading by angle (Shade Smooth by Angle marks every edge over 30
        # degrees, a smooth low-poly model's facets too) are left to the Creases detection in Auto,
        # which keeps the ones that are creases; Marked takes them as they are.
        marks = triangles["sharp_edges"]
        by_angle = triangles["sharp_by_angle"]
        if by_angle is not None and settings.features == "AUTO":
            marks = triangles["crease_edges"]
            self.notes.append(f"sharp marks on every edge over {by_angle:.0f} degrees read as smooth-by-angle "
                              "shading: Creases (Auto) decides which are creases (Marked takes them all)")
        sharp = renumbered[marks]
        sharp = np.unique(np.sort(sharp[sharp[:, 0] != sharp[:, 1]], axis=1), axis=0)
        # Only edges of faces (a loose edge marked sharp, or one of a face the zip dropped, is no crease).
        face_edges = np.sort(self.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        count = len(self.vertices)
        sharp = sharp[np.isin(sharp[:, 0] * count + sharp[:, 1], face_edges[:, 0] * count + face_edges[:, 1])]
        self.feature_edges = sharp if settings.features != "OFF" and len(sharp) else None
        if self.feature_edges is not None:
            self.notes.append(f"kept sharp: {len(sharp)} edges marked sharp or creased")
        self.options = {
            "levels": settings.levels, "scale": settings.scale, "seed": settings.seed,
            "sampling": settings.sampling, "search": settings.search, "max_size": settings.max_size,
            "bake": settings.bake, "bake_size": settings.bake_size, "bake_margin": settings.bake_margin,
            "bake_mode": settings.bake_mode, "height_weight": settings.height_weight,
            "sample_width": settings.sample_width if settings.sample_width > 0 else None,
            "features": settings.features.lower(), "feature_angle": math.degrees(settings.feature_angle),
            "bake_directory": settings.bake_directory,
        }
        self.bake_target = None
        self.added_uv_map = None
        self.seconds = {}
