"""The one place that knows both Blender (bpy) and the native core.

Everything that moves data between them lives here: reading the evaluated mesh and the sample image
out of Blender, building the result object, the colour attribute and the materials, the bake target
and the baked image. Bulk data moves only through ``foreach_get`` / ``foreach_set``.

Functions marked "worker-safe" touch no bpy data and may run on the operator's worker thread; all
others must run on Blender's main thread.
"""
import inspect
import math
import os
import time

import bpy
import numpy as np

from .core_loader import load_core

core = load_core()

RESULT_SUFFIX = ".surfsynth"
BAKED_SUFFIX = ".surfsynth.baked"
COLOR_ATTRIBUTE = "surfsynth"
UV_MAP_NAME = "SurfSynthUV"
SOURCE_KEY = "surfsynth_source"  # custom property naming the object a result or baked material belongs to


# --- defaults, read from the core so that they live in one place -------------------------------------------

def _parameter_defaults(function):
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def core_defaults():
    """Defaults of every setting the add-on exposes, taken from the core's own signatures. The core's
    max_size=None means "the default for the search": the add-on's Sample Size starts at the default
    of the default search (default_max_size_for)."""
    synthesize = _parameter_defaults(core.synthesize)
    defaults = {
        "levels": synthesize["levels"],
        "scale": core.synthesis.DEFAULT_SCALE,
        "seed": synthesize["seed"],
        "sampling": synthesize["sampling"],
        "sampling_modes": tuple(core.synthesis.SAMPLING_MODES),
        "search": synthesize["search"],
        "search_modes": tuple(core.synthesis.SEARCH_MODES),
        "max_size": default_max_size_for(synthesize["search"]),
        "max_levels": core._validate.MAX_LEVELS,
        "bake_size": 1024,
        "bake_margin": 8,
        "bake_mode": "faces",
        "bake_modes": ("faces",),
    }
    bake = getattr(core, "bake_texture", None) or getattr(core, "bake", None)
    if bake is not None:
        b = _parameter_defaults(bake)
        defaults["bake_size"] = b.get("size", defaults["bake_size"])
        defaults["bake_margin"] = b.get("margin", defaults["bake_margin"])
    if hasattr(core, "bake_texture"):
        defaults["bake_mode"] = _parameter_defaults(core.bake_texture)["mode"]
        defaults["bake_modes"] = tuple(inspect.getmodule(core.bake_texture).BAKE_MODES)  # core.bake is the function
    return defaults


def default_max_size_for(search):
    """The core's sample side for `search` when max_size is not given (1024 px for the coherent search,
    128 for the exact ones)."""
    return int(core.synthesis.default_max_size(search))


def core_version():
    return core.__version__


def bake_available():
    return hasattr(core, "bake_texture") or hasattr(core, "bake")


# --- colour encodings ----------------------------------------------------------------------------------------
# Samples are sRGB-encoded and synthesis copies their stored values (DESIGN.md "Output"). Blender's
# FLOAT_COLOR attributes hold scene-linear values, so the result is decoded once here; baked PNGs stay sRGB.

def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((np.maximum(c, 0.0) + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c):
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.maximum(c, 0.0) ** (1.0 / 2.4) - 0.055).astype(np.float32)


# --- reading Blender data ------------------------------------------------------------------------------------

def _matrix(obj):
    return np.array(obj.matrix_world, dtype=np.float64)


def _to_world(local, matrix):
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def mesh_triangles(obj, depsgraph, uv_name=None):
    """The evaluated mesh of `obj` (modifiers applied) as world-space triangles: n-gons are split by
    Blender's own loop triangulation and the winding is kept counter-clockwise seen from outside even
    under a mirroring transform. Returns (vertices (V, 3) float64, faces (F, 3) int64, uvs) where
    uvs is (F, 3, 2) float32 per face corner from the UV map `uv_name`, or None."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    try:
        mesh.calc_loop_triangles()
        local = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", local)
        faces = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", faces)
        uvs = None
        if uv_name is not None:
            layer = mesh.uv_layers.get(uv_name)
            if layer is None:
                raise ValueError(f"the evaluated mesh of {obj.name!r} has no UV map {uv_name!r}")
            corner_uvs = np.empty(len(mesh.loops) * 2, dtype=np.float32)
            layer.data.foreach_get("uv", corner_uvs)
            loops = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
            mesh.loop_triangles.foreach_get("loops", loops)
            uvs = corner_uvs.reshape(-1, 2)[loops].reshape(-1, 3, 2)
    finally:
        obj_eval.to_mesh_clear()
    matrix = _matrix(obj)
    vertices = _to_world(local.reshape(-1, 3).astype(np.float64), matrix)
    faces = faces.reshape(-1, 3).astype(np.int64)
    if np.linalg.det(matrix[:3, :3]) < 0:
        faces = faces[:, ::-1]
        if uvs is not None:
            uvs = uvs[:, ::-1]
    return vertices, faces, uvs


def zip_seams(vertices, faces):
    """Closes split seams: a boundary edge whose two end positions are exactly those of another
    boundary edge running the other way (as Blender meshes are split for UV seams or sharp edges, and
    PLY files store them) is merged with it, so the texture runs across the seam instead of meeting a
    boundary there. Vertices that merely touch elsewhere are left apart (merging those would make the
    mesh non-manifold). Returns (vertices, faces, number of vertices merged)."""
    count = len(vertices)
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    code = directed[:, 0] * count + directed[:, 1]
    boundary = directed[~np.isin(code, directed[:, 1] * count + directed[:, 0])]
    if len(boundary) == 0:
        return vertices, faces, 0
    _, position = np.unique(vertices, axis=0, return_inverse=True)
    position = position.reshape(-1)
    span = int(position.max()) + 1
    key = position[boundary[:, 0]] * span + position[boundary[:, 1]]
    twin_key = position[boundary[:, 1]] * span + position[boundary[:, 0]]
    keys, first, multiplicity = np.unique(key, return_index=True, return_counts=True)
    at = np.clip(np.searchsorted(keys, twin_key), 0, len(keys) - 1)
    # only unambiguous pairs: one edge each way, between different vertices
    paired = (keys[at] == twin_key) & (multiplicity[at] == 1) & (multiplicity[np.searchsorted(keys, key)] == 1)
    mine = np.nonzero(paired)[0]
    theirs = first[at[mine]]
    distinct = boundary[mine, 0] != boundary[theirs, 1]
    mine, theirs = mine[distinct], theirs[distinct]
    if len(mine) == 0:
        return vertices, faces, 0
    left = np.concatenate([boundary[mine, 0], boundary[mine, 1]])
    right = np.concatenate([boundary[theirs, 1], boundary[theirs, 0]])
    label = np.arange(count)
    while True:  # connected components of the merge pairs by label propagation
        low = np.minimum(label[left], label[right])
        changed = np.any(label[left] != low) or np.any(label[right] != low)
        np.minimum.at(label, left, low)
        np.minimum.at(label, right, low)
        label = label[label]
        if not changed:
            break
    representatives, compact = np.unique(label, return_inverse=True)
    merged = compact.reshape(-1)[faces]
    keep = (merged[:, 0] != merged[:, 1]) & (merged[:, 1] != merged[:, 2]) & (merged[:, 2] != merged[:, 0])
    return vertices[representatives], merged[keep], count - len(representatives)


def sample_pixels(image):
    """The sample as an H x W x 3 float32 array in its stored (sRGB) encoding, top row first."""
    width, height = image.size
    if width == 0 or height == 0:
        where = f" ({image.filepath})" if image.filepath else ""
        raise ValueError(f"the sample image {image.name!r} has no pixels: is its file missing?{where}")
    channels = image.channels
    flat = np.empty(width * height * channels, dtype=np.float32)
    image.pixels.foreach_get(flat)
    pixels = flat.reshape(height, width, channels)[::-1]
    if channels >= 3:
        rgb = pixels[:, :, :3]
    else:
        rgb = np.repeat(pixels[:, :, :1], 3, axis=2)
    # Float images are decoded to scene linear on load; byte images keep their stored sRGB values.
    if image.is_float and image.colorspace_settings.name not in ("Non-Color", "Raw"):
        rgb = linear_to_srgb(rgb)
    return np.ascontiguousarray(np.clip(rgb, 0.0, None), dtype=np.float32)


def read_sample(settings):
    """The settings' sample pixels (see sample_pixels): from the picked image, else from the file
    path, read through a temporary image datablock so that the .blend gains nothing."""
    if settings.sample_image is not None:
        return sample_pixels(settings.sample_image)
    path = bpy.path.abspath(settings.sample_path) if settings.sample_path else ""
    if not path:
        raise ValueError("no sample image: pick or open one in the SurfSynth panel")
    if not os.path.isfile(path):
        raise ValueError(f"the sample image file does not exist: {path}")
    before = set(bpy.data.images)
    try:
        image = bpy.data.images.load(path, check_existing=True)
    except RuntimeError as exc:
        raise ValueError(f"cannot read the sample image {path}: {exc}") from None
    try:
        return sample_pixels(image)
    finally:
        if image not in before:
            bpy.data.images.remove(image)


# --- estimate ------------------------------------------------------------------------------------------------
# Until the core offers an estimate, a rough model fitted to runs on 2 cores (planes of 26k faces with
# samples of 48-96 px, Suzanne with 260k faces and a 96 px sample): per finest face a fixed cost plus one
# per analysis candidate (about 2.7 m^2 for a prepared sample of side m), both per core; memory about
# 4 kB per finest face (Blender's peak in that 260k-face run: hierarchy, neighbourhoods, result arrays
# and the Blender mesh) plus the analysis pyramid.
SECONDS_PER_FACE_CORE = 1.2e-4
SECONDS_PER_FACE_CANDIDATE_CORE = 2.3e-8
CANDIDATES_PER_SAMPLE_PIXEL = 2.7
BYTES_PER_FINEST_FACE = 4000
BYTES_PER_SAMPLE_PIXEL = 400

_estimate_cache = {}


def _fan_triangles(mesh):
    """The polygons of an original (unevaluated) mesh as a triangle fan: enough for area estimates."""
    count = len(mesh.polygons)
    starts = np.empty(count, dtype=np.int64)
    totals = np.empty(count, dtype=np.int64)
    mesh.polygons.foreach_get("loop_start", starts)
    mesh.polygons.foreach_get("loop_total", totals)
    corners = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corners)
    per_polygon = np.maximum(totals - 2, 0)
    polygon = np.repeat(np.arange(count), per_polygon)
    first = np.cumsum(per_polygon) - per_polygon
    step = np.arange(len(polygon)) - np.repeat(first, per_polygon) + 1
    base = starts[polygon]
    return np.stack([corners[base], corners[base + step], corners[base + step + 1]], axis=1)


def _core_estimate(finest_faces, sample_size, levels, search):
    """The core's own forecast {'seconds', 'megabytes', 'knows_search'} when it has one, else None.
    knows_search is False when the core's model does not take the search (it models the exact search
    then: for the coherent one its time and memory can be far off)."""
    model = getattr(core, "estimate", None)
    if model is None:
        return None
    try:
        base_faces = max(1, finest_faces // 4 ** (levels - 1))
        knows_search = "search" in inspect.signature(model).parameters
        options = {"search": search} if knows_search else {}
        forecast = dict(model(base_faces, levels=levels, sample_size=sample_size, **options))
        return {"seconds": float(forecast["seconds"]), "megabytes": float(forecast["memory_mb"]),
                "knows_search": knows_search}
    except (TypeError, KeyError, ValueError):  # another signature than expected: keep the add-on's model
        return None


def estimate(obj, settings, image):
    """A rough forecast of the run the settings imply: {'finest_faces', 'base_faces', 'seconds',
    'megabytes', 'sample_size', 'knows_search'}. Uses the original mesh (not the evaluated one), so it
    is approximate when modifiers change the area a lot. The sample side is the one the run gets
    (settings.max_size, as SynthesisJob passes it). Raises ValueError when there is nothing to
    estimate."""
    mesh = obj.data
    width, height = image.size
    key = (obj.name, mesh.name, len(mesh.vertices), len(mesh.polygons), tuple(map(tuple, obj.matrix_world)),
           settings.levels, round(settings.scale, 6), width, height, settings.max_size, settings.search)
    cached = _estimate_cache.get(key)
    if cached is not None:
        return cached
    if width == 0 or height == 0:
        raise ValueError("the sample image has no pixels")
    if len(mesh.polygons) == 0:
        raise ValueError("the mesh has no faces")
    local = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", local)
    vertices = _to_world(local.reshape(-1, 3), _matrix(obj))
    faces = _fan_triangles(mesh)
    levels = settings.levels
    m = core._core.prepared_sample_size(height, width, levels, settings.max_size)
    base = max(8, int(round(core.base_faces_for_scale(vertices, faces, settings.scale, m, levels))))
    finest = base * 4 ** (levels - 1)
    forecast = _core_estimate(finest, m, levels, settings.search)
    if forecast is None:
        per_face = SECONDS_PER_FACE_CORE + SECONDS_PER_FACE_CANDIDATE_CORE * CANDIDATES_PER_SAMPLE_PIXEL * m * m
        forecast = {
            "seconds": finest * per_face / max(1, os.cpu_count() or 1),
            "megabytes": (finest * BYTES_PER_FINEST_FACE + m * m * BYTES_PER_SAMPLE_PIXEL) / 1e6,
            "knows_search": False,
        }
    forecast.update(finest_faces=finest, base_faces=base, sample_size=m)
    if len(_estimate_cache) > 64:
        _estimate_cache.clear()
    _estimate_cache[key] = forecast
    return forecast


# --- running the core (worker-safe) --------------------------------------------------------------------------

def synthesize(job, progress):
    """Runs the synthesis for a SynthesisJob's arrays. Worker-safe."""
    o = job.options
    return core.synthesize(job.vertices, job.faces, job.pixels, levels=o["levels"], scale=o["scale"],
                           seed=o["seed"], sampling=o["sampling"], search=o["search"], max_size=o["max_size"],
                           progress=progress)


def bake(job, result, progress=None):
    """Bakes the result onto the job's bake target (world space on both sides) in the job's bake
    mode; a core without bake_texture bakes the per-face colours. Worker-safe."""
    target = job.bake_target
    o = job.options
    if hasattr(core, "bake_texture"):
        return core.bake_texture(result, target["vertices"], target["faces"], target["uvs"], size=o["bake_size"],
                                 margin=o["bake_margin"], mode=o["bake_mode"], progress=progress)
    return core.bake(result.vertices, result.faces, result.face_colors, target["vertices"], target["faces"],
                     target["uvs"], size=o["bake_size"], margin=o["bake_margin"], progress=progress)


def metrics(result):
    return core.metrics.evaluate(result)


Cancelled = core.Cancelled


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
        self.pixels = read_sample(settings)
        vertices, faces, _ = mesh_triangles(obj, context.evaluated_depsgraph_get())
        if len(faces) == 0:
            raise ValueError(f"{obj.name!r} has no faces to synthesize on")
        self.input_faces = len(faces)
        self.vertices, self.faces, merged = zip_seams(vertices, faces)
        self.notes = [f"closed split seams: merged {merged} vertices"] if merged else []
        self.options = {
            "levels": settings.levels, "scale": settings.scale, "seed": settings.seed,
            "sampling": settings.sampling, "search": settings.search, "max_size": settings.max_size,
            "bake": settings.bake, "bake_size": settings.bake_size, "bake_margin": settings.bake_margin,
            "bake_mode": settings.bake_mode,
            "bake_directory": settings.bake_directory,
        }
        self.bake_target = None
        self.added_uv_map = None
        self.seconds = {}


# --- bake target: the original's UV map ------------------------------------------------------------------------

def _selection_state(mesh):
    state = {}
    for name, items in (("vertices", mesh.vertices), ("edges", mesh.edges), ("polygons", mesh.polygons)):
        for flag in ("select", "hide"):
            values = np.empty(len(items), dtype=bool)
            items.foreach_get(flag, values)
            state[name, flag] = values
    return state


def _restore_selection_state(mesh, state):
    for (name, flag), values in state.items():
        getattr(mesh, name).foreach_set(flag, values)


def add_smart_uv_map(context, obj, island_margin):
    """Adds a UV map made by Smart UV Project to `obj` (the one change the add-on makes to the user's
    object); selection, hidden state, active object and mode are put back as they were."""
    mesh = obj.data
    if len(mesh.uv_layers) >= 8:
        raise ValueError(f"{obj.name!r} has no room for another UV map (Blender allows 8)")
    view_layer = context.view_layer
    previous_active = view_layer.objects.active
    previous_mode = obj.mode
    was_hidden = obj.hide_get()
    state = _selection_state(mesh)
    uv = mesh.uv_layers.new(name=UV_MAP_NAME)
    uv_name = uv.name  # edit mode rebuilds the layers: keep the name, not the reference
    mesh.uv_layers.active = uv
    try:
        obj.hide_set(False)  # edit mode needs a visible object
        view_layer.objects.active = obj
        with context.temp_override(active_object=obj, object=obj, selected_objects=[obj],
                                   selected_editable_objects=[obj]):
            if previous_mode != 'OBJECT':
                bpy.ops.object.mode_set(mode='OBJECT')
            bpy.ops.object.mode_set(mode='EDIT')
            bpy.ops.mesh.reveal(select=False)
            bpy.ops.mesh.select_all(action='SELECT')
            bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=island_margin)
            bpy.ops.object.mode_set(mode='OBJECT')
    finally:
        _restore_selection_state(mesh, state)
        obj.hide_set(was_hidden)
        view_layer.objects.active = previous_active
    return uv_name


def remove_uv_map(obj, name):
    layer = obj.data.uv_layers.get(name)
    if layer is not None:
        obj.data.uv_layers.remove(layer)


def prepare_bake_target(context, job, obj):
    """Fills job.bake_target with the original's evaluated triangles and their UVs, adding a Smart UV
    Project map first when the object has none (recorded in job.added_uv_map so a cancel can undo it)."""
    mesh = obj.data
    if mesh.uv_layers.active is None:
        margin = job.options["bake_margin"] / job.options["bake_size"]
        job.added_uv_map = add_smart_uv_map(context, obj, island_margin=min(0.1, 2.0 * margin))
    uv_name = mesh.uv_layers.active.name
    vertices, faces, uvs = mesh_triangles(obj, context.evaluated_depsgraph_get(), uv_name)
    job.bake_target = {"vertices": vertices, "faces": faces, "uvs": uvs, "uv_name": uv_name}


# --- writing the results -------------------------------------------------------------------------------------

def result_name(obj_name):
    return obj_name + RESULT_SUFFIX


def target_object(context):
    """The object a run works on: the active object, or the original when the active one is a result
    of an earlier run (so that pressing Synthesize again re-runs it)."""
    obj = context.active_object
    source = obj.get(SOURCE_KEY) if obj is not None else None
    if source is not None and obj.name == result_name(source):
        original = bpy.data.objects.get(source)
        if original is not None and original.type == 'MESH':
            return original
    return obj


def _owned_by(id_block, obj_name):
    return id_block is not None and id_block.get(SOURCE_KEY) == obj_name


def remove_previous_result(obj):
    """Removes what an earlier run made for `obj`: the result object with its mesh and material, and
    the baked material slot with its material and image. Leaves everything else alone."""
    previous = bpy.data.objects.get(result_name(obj.name))
    if previous is not None and _owned_by(previous, obj.name):
        mesh = previous.data
        materials = [m for m in mesh.materials if _owned_by(m, obj.name)]
        bpy.data.objects.remove(previous)
        if mesh.users == 0:
            bpy.data.meshes.remove(mesh)
        for material in materials:
            if material.users == 0:
                bpy.data.materials.remove(material)
    slots = obj.data.materials
    for index in reversed(range(len(slots))):
        material = slots[index]
        if _owned_by(material, obj.name) and material.get("surfsynth_baked"):
            slots.pop(index=index)
            images = [n.image for n in material.node_tree.nodes if n.type == 'TEX_IMAGE' and n.image]
            if material.users == 0:
                bpy.data.materials.remove(material)
            for image in images:
                if image.users == 0 and _owned_by(image, obj.name):
                    bpy.data.images.remove(image)


def _new_mesh(name, vertices, faces):
    """A mesh from (V, 3) positions and (F, 3) triangles through foreach_set (one call per array)."""
    mesh = bpy.data.meshes.new(name)
    count = len(faces)
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(vertices, dtype=np.float32).ravel())
    mesh.loops.add(3 * count)
    mesh.loops.foreach_set("vertex_index", np.ascontiguousarray(faces, dtype=np.int32).ravel())
    mesh.polygons.add(count)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * count, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(count, 3, dtype=np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(count, dtype=bool))
    mesh.update(calc_edges=True)
    return mesh


def _principled(material):
    material.use_nodes = True
    nodes = material.node_tree.nodes
    bsdf = next(n for n in nodes if n.type == 'BSDF_PRINCIPLED')
    bsdf.inputs["Roughness"].default_value = 0.6
    return material.node_tree, bsdf


def _color_attribute_material(name, attribute, owner):
    material = bpy.data.materials.new(name)
    material[SOURCE_KEY] = owner
    tree, bsdf = _principled(material)
    node = tree.nodes.new("ShaderNodeVertexColor")
    node.layer_name = attribute
    node.location = (bsdf.location.x - 300, bsdf.location.y)
    tree.links.new(node.outputs["Color"], bsdf.inputs["Base Color"])
    return material


def create_result_object(context, obj, result):
    """The new object `<name>.surfsynth`: the finest synthesized surface in `obj`'s local frame with
    the same transform and collections, a face-corner colour attribute and a material showing it.
    Returns (object, seconds spent writing the colour attribute)."""
    name = result_name(obj.name)
    matrix = _matrix(obj)
    linear = matrix[:3, :3]
    local = (result.vertices - matrix[:3, 3]) @ np.linalg.inv(linear).T
    faces = np.asarray(result.faces)
    if np.linalg.det(linear) < 0:  # the mirroring transform flips it back to counter-clockwise
        faces = faces[:, ::-1]
    mesh = _new_mesh(name, local, faces)
    t = time.perf_counter()
    attribute = mesh.color_attributes.new(COLOR_ATTRIBUTE, 'FLOAT_COLOR', 'CORNER')
    rgba = np.ones((len(faces), 4), dtype=np.float32)
    rgba[:, :3] = srgb_to_linear(result.face_colors)
    attribute.data.foreach_set("color", np.repeat(rgba, 3, axis=0).ravel())
    mesh.color_attributes.active_color = attribute
    seconds_attribute = time.perf_counter() - t
    mesh.materials.append(_color_attribute_material(name, COLOR_ATTRIBUTE, obj.name))
    new = bpy.data.objects.new(name, mesh)
    new[SOURCE_KEY] = obj.name
    new.matrix_world = obj.matrix_world.copy()
    collections = obj.users_collection or (context.scene.collection,)
    for collection in collections:
        collection.objects.link(new)
    return new, seconds_attribute


def _bake_path(directory, obj_name):
    filename = bpy.path.clean_name(obj_name) + "_surfsynth_baked.png"
    if directory.startswith("//") and not bpy.data.filepath:
        return None  # an unsaved file has no folder to be relative to: the image is packed instead
    return os.path.join(bpy.path.abspath(directory), filename)


def baked_rgba(pixels):
    """The core's baked texels (size, size, C) as RGBA for Blender, rows bottom first, clipped to [0, 1]:
    grey (C = 1) is repeated into R, G and B; grey + alpha (C = 2) and RGBA (C = 4) keep their alpha;
    C = 1 and 3 get alpha 1. Returns (rgba (size, size, 4) float32, whether the bake has alpha)."""
    pixels = np.asarray(pixels, dtype=np.float32)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or not 1 <= pixels.shape[2] <= 4:
        raise ValueError(f"the baked image must be (size, size, 1..4), got shape {pixels.shape}")
    channels = pixels.shape[2]
    colour_channels = 1 if channels <= 2 else 3
    rgba = np.ones((*pixels.shape[:2], 4), dtype=np.float32)
    rgba[:, :, :3] = pixels[::-1, :, :colour_channels]  # Blender's rows start at the bottom; grey broadcasts
    has_alpha = channels in (2, 4)
    if has_alpha:
        rgba[:, :, 3] = pixels[::-1, :, -1]
    return np.clip(rgba, 0.0, 1.0), has_alpha


def write_baked_image(obj, baked, directory):
    """The baked texels as an sRGB image datablock, saved as PNG in `directory` (or packed into the
    .blend when the file is unsaved and the folder relative). A bake with alpha (a grey + alpha or
    RGBA sample baked in sample mode) keeps it: the image and PNG are RGBA, straight alpha, and
    texels outside the islands and the margin are transparent. Returns the image."""
    name = obj.name + BAKED_SUFFIX
    rgba, has_alpha = baked_rgba(baked.image)
    height, width = rgba.shape[:2]
    image = bpy.data.images.new(name, width, height, alpha=has_alpha)
    image[SOURCE_KEY] = obj.name
    image.colorspace_settings.name = "sRGB"
    image.pixels.foreach_set(rgba.ravel())
    path = _bake_path(directory, obj.name)
    if path is None:
        image.pack()
    else:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        image.filepath_raw = path
        image.file_format = 'PNG'
        image.save()
    return image


def add_baked_material(obj, image, uv_name):
    """A material showing `image` through the UV map `uv_name`, in a new slot at the end of `obj`'s
    material list. Faces keep their material index: if the object had no material, every face shows
    the baked one. Returns the slot index."""
    material = bpy.data.materials.new(obj.name + BAKED_SUFFIX)
    material[SOURCE_KEY] = obj.name
    material["surfsynth_baked"] = True
    tree, bsdf = _principled(material)
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    texture.location = (bsdf.location.x - 320, bsdf.location.y)
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_name
    uv.location = (texture.location.x - 220, texture.location.y)
    tree.links.new(uv.outputs["UV"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], bsdf.inputs["Base Color"])
    obj.data.materials.append(material)
    return len(obj.data.materials) - 1


def finish(context, job, result, baked):
    """Writes a finished run into the scene (main thread): replaces the previous result, makes the
    result object and, when baked, the image and the material slot. Returns (object, stats dict)."""
    obj = bpy.data.objects.get(job.object_name)
    if obj is None:
        raise ValueError(f"the object {job.object_name!r} was removed while SurfSynth was running")
    remove_previous_result(obj)
    t = time.perf_counter()
    new, seconds_attribute = create_result_object(context, obj, result)
    info = {"seconds_attribute": seconds_attribute, "seconds_result_object": time.perf_counter() - t,
            "object": new.name, "notes": [*job.notes, *result.stats.get("notes", [])],
            "warnings": list(result.stats.get("warnings", []))}
    if baked is not None:
        t = time.perf_counter()
        image = write_baked_image(obj, baked, job.options["bake_directory"])
        info["seconds_baked_image"] = time.perf_counter() - t
        info["baked_image"] = image.name
        info["baked_path"] = bpy.path.abspath(image.filepath_raw) if image.filepath_raw else None
        info["baked_slot"] = add_baked_material(obj, image, job.bake_target["uv_name"])
        info["added_uv_map"] = job.added_uv_map
    return new, info
