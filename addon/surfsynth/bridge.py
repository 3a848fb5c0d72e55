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
import shutil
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
    """Defaults of every setting the add-on exposes: limits and option defaults from core.limits (which
    the native core owns), the choices' defaults from the core's signatures. The core's max_size=None
    means "the default for the search": the add-on's Sample Size starts at the default search's."""
    limits = core.limits
    synthesize = _parameter_defaults(core.synthesize)
    bake = _parameter_defaults(core.bake_texture)
    return {
        "levels": limits.DEFAULT_LEVELS,
        "max_levels": limits.MAX_LEVELS,
        "scale": limits.DEFAULT_SCALE,
        "seed": synthesize["seed"],
        "sampling": synthesize["sampling"],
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


# --- colour encodings ----------------------------------------------------------------------------------------
# Samples are sRGB-encoded and synthesis copies their stored values (docs/design.md "Baking"). Blender's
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
    t = evaluated_triangles(obj, depsgraph, uv_name)
    return t["vertices"], t["faces"], t["uvs"]


def evaluated_triangles(obj, depsgraph, uv_name=None, tangent_frames=False):
    """mesh_triangles as a dict {"vertices", "faces", "uvs"}, "sharp_edges" (E, 2) int64 vertex pairs of
    the edges marked sharp or given a crease (the lines a user wants kept sharp), "crease_edges" those
    with a crease, "sharp_by_angle" (marked_sharp_edges), and, with
    tangent_frames, the corners' world-space frames for normal maps: "tangents" (F, 3, 4) MikkTSpace tangent and bitangent sign as
    Blender computes them for `uv_name` (None when Blender cannot: n-gons; the core then derives them
    from the UVs, and "notes" says so) and "normals" (F, 3, 3) the shading normals (flat or smooth as
    the mesh is shaded, custom normals included)."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    out = {"uvs": None, "tangents": None, "normals": None, "notes": []}
    try:
        mesh.calc_loop_triangles()
        local = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", local)
        faces = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", faces)
        loops = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
        mesh.loop_triangles.foreach_get("loops", loops)
        if uv_name is not None:
            layer = mesh.uv_layers.get(uv_name)
            if layer is None:
                raise ValueError(f"the evaluated mesh of {obj.name!r} has no UV map {uv_name!r}")
            corner_uvs = np.empty(len(mesh.loops) * 2, dtype=np.float32)
            layer.data.foreach_get("uv", corner_uvs)
            out["uvs"] = corner_uvs.reshape(-1, 2)[loops].reshape(-1, 3, 2)
        if tangent_frames:
            out["tangents"], out["normals"] = _corner_frames(mesh, uv_name, loops, out["notes"])
        out["sharp_edges"], out["crease_edges"], out["sharp_by_angle"] = marked_sharp_edges(mesh)
    finally:
        obj_eval.to_mesh_clear()
    matrix = _matrix(obj)
    out["vertices"] = _to_world(local.reshape(-1, 3).astype(np.float64), matrix)
    out["faces"] = faces.reshape(-1, 3).astype(np.int64)
    linear = matrix[:3, :3]
    mirrored = np.linalg.det(linear) < 0
    if out["normals"] is not None:  # normals transform by the inverse transpose, tangents as positions
        normals = out["normals"] @ np.linalg.inv(linear)
        out["normals"] = (normals / np.maximum(np.linalg.norm(normals, axis=2, keepdims=True), 1e-30)).astype(np.float32)
    if out["tangents"] is not None:
        tangents = out["tangents"]
        tangents[:, :, :3] = tangents[:, :, :3] @ linear.T
        if mirrored:  # a mirror turns n x t against the mirrored bitangent
            tangents[:, :, 3] *= -1
    if mirrored:
        out["faces"] = out["faces"][:, ::-1]
        for key in ("uvs", "tangents", "normals"):
            if out[key] is not None:
                out[key] = np.ascontiguousarray(out[key][:, ::-1])
    return out


def _edge_flags(mesh, attribute, legacy):
    """Per edge: the attribute's values (Blender 4: "sharp_edge", "crease_edge"), or the MeshEdge
    property of Blender 3.x (use_edge_sharp, crease); zeros when the mesh has neither."""
    count = len(mesh.edges)
    layer = mesh.attributes.get(attribute)
    if layer is not None and layer.domain == 'EDGE' and len(layer.data) == count:
        values = np.empty(count, dtype=np.float32 if layer.data_type == 'FLOAT' else bool)
        layer.data.foreach_get("value", values)
        return values.astype(np.float32)
    if count and hasattr(mesh.edges[0], legacy):
        values = np.empty(count, dtype=np.float32 if legacy == "crease" else bool)
        mesh.edges.foreach_get(legacy, values)
        return values.astype(np.float32)
    return np.zeros(count, dtype=np.float32)


def marked_sharp_edges(mesh):
    """The user's marks, as (E, 2) int64 vertex pairs: (the edges marked sharp (Mark Sharp) or with an
    edge crease, the edges with a crease only, the angle in degrees when the sharp marks are exactly
    the edges sharper than it, else None)."""
    count = len(mesh.edges)
    if count == 0:
        none = np.zeros((0, 2), dtype=np.int64)
        return none, none, None
    sharp = _edge_flags(mesh, "sharp_edge", "use_edge_sharp") > 0
    creased = _edge_flags(mesh, "crease_edge", "crease") > 0
    pairs = np.empty(count * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", pairs)
    pairs = pairs.reshape(-1, 2).astype(np.int64)
    return pairs[sharp | creased], pairs[creased], _marked_by_angle(mesh, sharp)


def _marked_by_angle(mesh, sharp):
    """The angle (degrees) above which every edge between two faces is marked sharp and below which
    none is, when `sharp` is such a set: what Shade Smooth by Angle and Auto Smooth write (Blender
    4.1+ marks "sharp_edge" on every edge over 30 degrees), shading rather than a user's choice of
    lines. None otherwise (hand-picked marks: some marked edge is flatter than an unmarked one)."""
    if not sharp.any() or len(mesh.polygons) == 0:
        return None
    normals = np.empty(len(mesh.polygons) * 3, dtype=np.float32)
    mesh.polygons.foreach_get("normal", normals)
    normals = normals.reshape(-1, 3).astype(np.float64)
    totals = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", totals)
    edge_of_loop = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("edge_index", edge_of_loop)
    polygon_of_loop = np.repeat(np.arange(len(totals)), totals)
    order = np.argsort(edge_of_loop, kind="stable")
    edges, polygons = edge_of_loop[order], polygon_of_loop[order]
    uses = np.bincount(edges, minlength=len(sharp))
    first = np.searchsorted(edges, np.arange(len(sharp)))
    between = np.flatnonzero(uses == 2)  # edges between two faces
    if len(between) == 0:
        return None
    a, b = polygons[first[between]], polygons[first[between] + 1]
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normals[a], normals[b]), -1.0, 1.0)))
    marked = sharp[between]
    if not marked.any() or angle[marked].min() < 1.0:  # a mark on a flat edge is a choice
        return None
    if (~marked).any() and angle[~marked].max() >= angle[marked].min() - 1e-3:
        return None
    return float(angle[marked].min())


def _corner_frames(mesh, uv_name, loops, notes):
    """(tangents (F, 3, 4), normals (F, 3, 3)) in the object's space for the triangles' loops."""
    count = len(mesh.loops)
    if hasattr(mesh, "corner_normals"):  # Blender 4.1 and later
        normals = np.empty(count * 3, dtype=np.float32)
        mesh.corner_normals.foreach_get("vector", normals)
    else:
        mesh.calc_normals_split()
        normals = np.empty(count * 3, dtype=np.float32)
        mesh.loops.foreach_get("normal", normals)
    normals = normals.reshape(-1, 3)[loops].reshape(-1, 3, 3)
    tangents = None
    try:
        mesh.calc_tangents(uvmap=uv_name)
    except RuntimeError as exc:
        notes.append(f"normal map tangents from the UV map, not MikkTSpace ({str(exc).strip()})")
    else:
        values = np.empty(count * 3, dtype=np.float32)
        mesh.loops.foreach_get("tangent", values)
        signs = np.empty(count, dtype=np.float32)
        mesh.loops.foreach_get("bitangent_sign", signs)
        tangents = np.concatenate([values.reshape(-1, 3), signs[:, None]], axis=1)[loops].reshape(-1, 3, 4)
        tangents = tangents.astype(np.float64)
    return tangents, normals.astype(np.float64)


def zip_seams(vertices, faces):
    """Closes split seams: a boundary edge whose two end positions are exactly those of another
    boundary edge running the other way (as Blender meshes are split for UV seams or sharp edges, and
    PLY files store them) is merged with it, so the texture runs across the seam instead of meeting a
    boundary there. Vertices that merely touch elsewhere are left apart (merging those would make the
    mesh non-manifold). Returns (vertices, faces, number of vertices merged, new index of every old
    vertex)."""
    count = len(vertices)
    identity = np.arange(count)
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    code = directed[:, 0] * count + directed[:, 1]
    boundary = directed[~np.isin(code, directed[:, 1] * count + directed[:, 0])]
    if len(boundary) == 0:
        return vertices, faces, 0, identity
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
        return vertices, faces, 0, identity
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
    compact = compact.reshape(-1)
    merged = compact[faces]
    keep = (merged[:, 0] != merged[:, 1]) & (merged[:, 1] != merged[:, 2]) & (merged[:, 2] != merged[:, 0])
    return vertices[representatives], merged[keep], count - len(representatives), compact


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


def read_sample(settings, obj=None):
    """The sample the settings name: the picked image's pixels (see sample_pixels) or the image file,
    read through a temporary image datablock so that the .blend gains nothing; or, for the material
    kinds, a core Material (read_material_folder, material_from_object)."""
    if settings.sample_kind == "MATERIAL_FOLDER":
        return read_material_folder(settings.material_folder, settings.normal_convention)
    if settings.sample_kind == "OBJECT_MATERIAL":
        return material_from_object(obj, settings.source_material)
    if settings.sample_image is not None:
        return sample_pixels(settings.sample_image)
    path = bpy.path.abspath(settings.sample_path) if settings.sample_path else ""
    if not path:
        raise ValueError("no sample image: pick or open one in the SurfSynth panel")
    if not os.path.isfile(path):
        raise ValueError(f"the sample image file does not exist: {path}")
    with _temporary_image(path) as image:
        return sample_pixels(image)


class _temporary_image:
    """An image datablock loaded from `path` for reading, removed afterwards unless it was there.
    With a colour space the image is always a fresh copy in it (the scene's own datablock of that
    file may hold it converted to another)."""

    def __init__(self, path, colorspace=None):
        self.path, self.colorspace = path, colorspace

    def __enter__(self):
        self.before = set(bpy.data.images)
        try:
            self.image = bpy.data.images.load(self.path, check_existing=self.colorspace is None)
        except RuntimeError as exc:
            raise ValueError(f"cannot read the image {self.path}: {str(exc).strip()}") from None
        if self.colorspace is not None and self.image not in self.before:
            self.image.colorspace_settings.name = self.colorspace
        return self.image

    def __exit__(self, *exc):
        if self.image not in self.before:
            bpy.data.images.remove(self.image)
        return False


# --- material samples ----------------------------------------------------------------------------------------
# The core reads PNG itself at full depth; every other format (JPEG, EXR, TIFF...) is read by Blender, as
# stored (Non-Color: no colour transform), so that no Pillow is needed in Blender's Python.

def read_map_file(path):
    """One map file as a core ImageFile (pixels with their bit depth), values as stored in the file."""
    if path.lower().endswith(".png"):
        try:
            return core.read_image(path)
        except ValueError:
            pass  # a PNG variant the core leaves to Pillow (palette, interlaced): Blender reads it
    with _temporary_image(path, colorspace="Non-Color") as image:
        pixels = _image_pixels(image)
        if pixels is None:
            raise ValueError(f"cannot read the image {path}: it has no pixels")
        return core.ImageFile(pixels, 32 if image.is_float else 8, path)


def _image_pixels(image):
    """An image datablock's pixels (H, W, C) float32, top row first, as Blender holds them; None when empty."""
    width, height = image.size
    if width == 0 or height == 0:
        return None
    flat = np.empty(width * height * image.channels, dtype=np.float32)
    image.pixels.foreach_get(flat)
    return np.ascontiguousarray(flat.reshape(height, width, image.channels)[::-1])


def read_material_folder(folder, normal_convention="AUTO"):
    """The core Material of a folder of maps (names as core.find_material_maps knows them).
    normal_convention: "AUTO" (from the file names), "GL" or "DX" (for a map the names do not tell)."""
    path = bpy.path.abspath(folder) if folder else ""
    if not path:
        raise ValueError("no material folder: choose one in the SurfSynth panel")
    sources, notes = core.find_material_maps(path)
    maps = {kind: read_map_file(file) for kind, file in sources.items()}
    convention = None if normal_convention == "AUTO" else normal_convention.lower()
    material = core.load_material(maps, normal_convention=convention, name=os.path.basename(os.path.normpath(path)))
    material.notes[:0] = notes
    return material


def _image_of_datablock(image, colour):
    """A material's image texture as a core ImageFile: its file when it is on disk (full depth, as
    stored), else its pixels (packed or generated), float colour images taken back to their sRGB values."""
    path = bpy.path.abspath(image.filepath, library=image.library) if image.filepath else ""
    if image.source == 'FILE' and image.packed_file is None and path and os.path.isfile(path):
        return read_map_file(path)
    pixels = _image_pixels(image)
    if pixels is None:
        raise ValueError(f"the image {image.name!r} has no pixels: is its file missing?")
    if colour and image.is_float and image.colorspace_settings.name not in ("Non-Color", "Raw"):
        pixels[:, :, :3] = linear_to_srgb(pixels[:, :, :3])
    return core.ImageFile(pixels, 32 if image.is_float else 8, path or None)


def _image_feeding(socket):
    """(image, channel) of the image texture linked into `socket`, directly, through reroutes or
    through a Separate RGB/Color node (channel 0..2 of it); (None, None) when there is none."""
    while socket.is_linked:
        link = socket.links[0]
        node = link.from_node
        if node.type == 'TEX_IMAGE':
            return node.image, None
        if node.type == 'REROUTE':
            socket = node.inputs[0]
            continue
        if node.type in ('SEPRGB', 'SEPARATE_COLOR'):
            image, _ = _image_feeding(node.inputs[0])
            return image, "RGB".index(link.from_socket.name[0]) if link.from_socket.name[0] in "RGB" else None
        return None, None
    return None, None


def _linked_node(socket, types):
    if socket.is_linked and socket.links[0].from_node.type in types:
        return socket.links[0].from_node
    return None


def _output_and_principled(material):
    """The active Material Output node and the Principled BSDF feeding its Surface (else the first
    Principled BSDF of the tree); either may be None."""
    nodes = material.node_tree.nodes
    output = next((n for n in nodes if n.type == 'OUTPUT_MATERIAL' and n.is_active_output), None)
    bsdf = _linked_node(output.inputs["Surface"], {'BSDF_PRINCIPLED'}) if output is not None else None
    return output, bsdf or next((n for n in nodes if n.type == 'BSDF_PRINCIPLED'), None)


def material_from_object(obj, material=None):
    """The core Material of the image textures feeding a Principled BSDF: `material`, or the
    object's active one. Base Color, Roughness, Metallic (directly or through a Separate Color
    node), Normal through a tangent-space Normal Map node (Blender's OpenGL convention), height from
    a Bump node there or a Displacement node on the output. Raises ValueError naming what is missing."""
    if material is None:
        material = own_material(obj)
    if material is None:
        raise ValueError("no material to read: the object has none (besides SurfSynth's bakes); pick one or "
                         "choose another sample")
    if not material.use_nodes or material.node_tree is None:
        raise ValueError(f"the material {material.name!r} uses no nodes: it has no image textures to read")
    output, bsdf = _output_and_principled(material)
    if bsdf is None:
        raise ValueError(f"the material {material.name!r} has no Principled BSDF")
    found = {}  # map name -> (image, channel)
    for name, socket in (("base_color", "Base Color"), ("roughness", "Roughness"), ("metallic", "Metallic")):
        image, channel = _image_feeding(bsdf.inputs[socket])
        if image is not None:
            found[name] = (image, channel)
    normal_input = bsdf.inputs["Normal"]
    bump = _linked_node(normal_input, {'BUMP'})
    if bump is not None:
        image, channel = _image_feeding(bump.inputs["Height"])
        if image is not None:
            found["height"] = (image, channel)
        normal_input = bump.inputs["Normal"]
    normal_map = _linked_node(normal_input, {'NORMAL_MAP'})
    if normal_map is not None:
        if normal_map.space != 'TANGENT':
            raise ValueError(f"material map 'normal': the Normal Map node of {material.name!r} is in "
                             f"{normal_map.space.lower()} space; only tangent-space normal maps can be synthesized")
        image, _ = _image_feeding(normal_map.inputs["Color"])
        if image is not None:
            found["normal_gl"] = (image, None)
    if output is not None and "height" not in found:
        displacement = _linked_node(output.inputs["Displacement"], {'DISPLACEMENT'})
        if displacement is not None:
            image, channel = _image_feeding(displacement.inputs["Height"])
            if image is not None:
                found["height"] = (image, channel)
    if "base_color" not in found:
        raise ValueError(f"material map 'base_color': no image texture feeds the Base Color of "
                         f"{material.name!r}'s Principled BSDF")
    maps = {}
    for name, (image, channel) in found.items():
        read = _image_of_datablock(image, colour=name == "base_color")
        if channel is not None:
            channel = channel if read.pixels.shape[2] >= 3 else 0  # grey: R, G and B are the grey value
            read = core.ImageFile(np.ascontiguousarray(read.pixels[:, :, channel:channel + 1]), read.bit_depth,
                                  read.path)
        maps[name] = read
    return core.load_material(maps, name=material.name)


def own_material(obj):
    """The object's active material, or its first, that is not a SurfSynth bake (a re-run must not
    take the previous run's result as its sample); None when there is none."""
    if obj is None:
        return None
    candidates = [obj.active_material] + [slot.material for slot in obj.material_slots]
    return next((m for m in candidates if m is not None and not m.get("surfsynth_baked")), None)


def sample_dimensions(settings, obj=None):
    """(width, height) of the sample the settings name (a material's base colour), for the estimate;
    cached for folders, whose files are only looked at when they change. Raises ValueError."""
    if settings.sample_kind == "IMAGE":
        image = settings.sample_image
        if image is None:
            raise ValueError("pick a sample image")
        return tuple(image.size)
    if settings.sample_kind == "MATERIAL_FOLDER":
        folder = bpy.path.abspath(settings.material_folder) if settings.material_folder else ""
        if not folder or not os.path.isdir(folder):
            raise ValueError("choose a material folder")
        key = (folder, os.stat(folder).st_mtime_ns)
        if key not in _dimension_cache:
            sources, _ = core.find_material_maps(folder)
            if "base_color" not in sources:
                raise ValueError("the material folder has no base colour map")
            _dimension_cache.clear()
            _dimension_cache[key] = tuple(core.image_size(sources["base_color"]))
        return _dimension_cache[key]
    material = settings.source_material or own_material(obj)
    if material is None or not material.use_nodes:
        raise ValueError("the object has no node material to read")
    _, bsdf = _output_and_principled(material)
    image = _image_feeding(bsdf.inputs["Base Color"])[0] if bsdf is not None else None
    if image is None:
        raise ValueError(f"no image texture feeds {material.name!r}'s Base Color")
    return tuple(image.size)


_dimension_cache = {}


# --- estimate ------------------------------------------------------------------------------------------------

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
    local = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", local)
    vertices = _to_world(local.reshape(-1, 3), _matrix(obj))
    faces = _fan_triangles(mesh)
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


# --- running the core (worker-safe) --------------------------------------------------------------------------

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
        self.vertices, self.faces, merged, renumbered = zip_seams(vertices, faces)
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


# --- bake target: the original's UV map ------------------------------------------------------------------------

# Blender keeps selection and hidden state as internal boolean attributes, created on first write (the
# UV editor's selection too, since 5.x, shared by all UV maps; Smart UV Project sets it): each is put
# back, or removed when the mesh had none.
STATE_ATTRIBUTES = (".select_", ".hide_", ".uv_select_")


def _state_attribute_names(mesh):
    return [a.name for a in mesh.attributes if a.name.startswith(STATE_ATTRIBUTES) and a.data_type == 'BOOLEAN']


def _selection_state(mesh):
    state = {}
    for name, items in (("vertices", mesh.vertices), ("edges", mesh.edges), ("polygons", mesh.polygons)):
        for flag in ("select", "hide"):
            values = np.empty(len(items), dtype=bool)
            items.foreach_get(flag, values)
            state[name, flag] = values
    attributes = {}
    for name in _state_attribute_names(mesh):
        data = mesh.attributes[name].data
        values = np.empty(len(data), dtype=bool)
        data.foreach_get("value", values)
        attributes[name] = values
    state["attributes"] = attributes
    return state


def _restore_selection_state(mesh, state):
    for key, values in state.items():
        if key != "attributes":
            getattr(mesh, key[0]).foreach_set(key[1], values)
    saved = state["attributes"]
    for name in _state_attribute_names(mesh):
        attribute = mesh.attributes[name]
        if name in saved and len(attribute.data) == len(saved[name]):
            attribute.data.foreach_set("value", saved[name])
        elif name not in saved:
            mesh.attributes.remove(attribute)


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
    frames = job.material is not None and "normal" in job.material.maps
    target = evaluated_triangles(obj, context.evaluated_depsgraph_get(), uv_name, tangent_frames=frames)
    job.notes.extend(target.pop("notes"))
    job.bake_target = dict(target, uv_name=uv_name)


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


def mark_sharp(mesh, pairs):
    """Marks the edges (a, b) of `mesh` sharp, so that the smooth-shaded result shows its creases as
    creases (Blender 4.1+: the "sharp_edge" attribute; 3.x: use_edge_sharp with Auto Smooth at 180
    degrees, so that only the marks split the normals)."""
    if pairs is None or len(pairs) == 0:
        return 0
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", edges)
    edges = np.sort(edges.reshape(-1, 2).astype(np.int64), axis=1)
    count = len(mesh.vertices)
    wanted = np.sort(np.asarray(pairs, dtype=np.int64), axis=1)
    flags = np.isin(edges[:, 0] * count + edges[:, 1], wanted[:, 0] * count + wanted[:, 1])
    if hasattr(mesh, "use_auto_smooth"):  # Blender before 4.1
        mesh.edges.foreach_set("use_edge_sharp", flags)
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = math.pi
    else:
        layer = mesh.attributes.get("sharp_edge") or mesh.attributes.new("sharp_edge", 'BOOLEAN', 'EDGE')
        layer.data.foreach_set("value", flags)
    return int(flags.sum())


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
    mark_sharp(mesh, getattr(result, "feature_edges", None))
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


def _bake_path(directory, obj_name, what="baked"):
    filename = bpy.path.clean_name(obj_name) + f"_surfsynth_{what}.png"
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


# Maps written as 16-bit PNG whatever their input: their gradients are what a renderer uses, and 8 bits
# band them. Any other map is written at 16 bits when it came in deeper than 8.
SIXTEEN_BIT_MAPS = ("normal", "height")


def baked_map_bits(name, material):
    return 16 if name in SIXTEEN_BIT_MAPS or material.bit_depths.get(name, 8) > 8 else 8


def write_baked_map_files(obj, baked, material, directory):
    """Each baked map as a PNG at its depth (the core writes it: no 8-bit step) in `directory`, or in
    a scratch folder when the .blend is unsaved and the folder relative (load_baked_maps packs those).
    The part of finishing that can fail (disk, permissions): it runs before the scene is touched, and
    a failure removes what it wrote. Returns [(map, written path, final path or None, bits)]."""
    import tempfile

    files, scratch = [], None
    try:
        for name, texels in baked.items():
            bits = baked_map_bits(name, material)
            path = _bake_path(directory, obj.name, name)
            if path is None:
                scratch = scratch or tempfile.mkdtemp(prefix="surfsynth-bake-")
                written = os.path.join(scratch, os.path.basename(_bake_path("/", obj.name, name)))
            else:
                os.makedirs(os.path.dirname(path), exist_ok=True)
                written = path
            core.write_png(written, texels, bits)
            files.append((name, written, path, bits))
    except BaseException:
        for _, written, _, _ in files:
            if os.path.isfile(written):
                os.remove(written)
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
        raise
    return files


def load_baked_maps(obj, files):
    """The written PNGs as image datablocks (base colour sRGB, the others Non-Color), packed when
    they were written to a scratch folder. Returns {map: (image, final path or None, bits)}."""
    out, scratch = {}, set()
    try:
        for name, written, path, bits in files:
            image = bpy.data.images.load(written)
            out[name] = (image, path, bits)
            image.name = f"{obj.name}{BAKED_SUFFIX}.{name}"
            image[SOURCE_KEY] = obj.name
            image.colorspace_settings.name = "sRGB" if name == "base_color" else "Non-Color"
            if path is None:
                image.pack()
                scratch.add(os.path.dirname(written))
    except BaseException:
        for image, _, _ in out.values():
            bpy.data.images.remove(image)
        raise
    finally:
        for folder in scratch:
            shutil.rmtree(folder, ignore_errors=True)
    return out


def add_baked_material(obj, images, uv_name, bump_distance=0.01):
    """A material showing the baked `images` ({map name: image}; base_color at least) through the UV
    map `uv_name`, in a new slot at the end of `obj`'s material list: base colour, roughness, metallic
    and opacity into the Principled BSDF, the normal map through a tangent-space Normal Map node into
    its Normal; the height through a Bump node into Normal when there is no normal map, else as the
    material's displacement (a Displacement node on the output); bump_distance scene units for the
    full height range; other maps (ambient occlusion, extras) as image nodes left for the user to wire. Faces keep
    their material index: if the object had no material, every face shows the baked one. Returns
    the slot index."""
    material = bpy.data.materials.new(obj.name + BAKED_SUFFIX)
    material[SOURCE_KEY] = obj.name
    material["surfsynth_baked"] = True
    tree, bsdf = _principled(material)
    x, y = bsdf.location.x, bsdf.location.y
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_name
    uv.location = (x - 1000, y)
    textures = {}
    for row, (name, image) in enumerate(images.items()):
        node = tree.nodes.new("ShaderNodeTexImage")
        node.image = image
        node.label = name.replace("_", " ").title()
        node.location = (x - 720, y - 300 * row)
        tree.links.new(uv.outputs["UV"], node.inputs["Vector"])
        textures[name] = node
    for name, socket in (("base_color", "Base Color"), ("roughness", "Roughness"), ("metallic", "Metallic"),
                         ("opacity", "Alpha")):
        if name in textures:
            tree.links.new(textures[name].outputs["Color"], bsdf.inputs[socket])
    # Normal <- Normal Map <- the normal image, directly. A height map goes through a Bump node into
    # Normal when there is no normal map; with one (which already holds the relief, and under which
    # Cycles' Normal Map node would drop a bump), the height is the material's displacement, as Node
    # Wrangler and Poly Haven wire map sets: real relief where the user turns displacement on.
    if "normal" in textures:
        normal_map = tree.nodes.new("ShaderNodeNormalMap")
        normal_map.space = 'TANGENT'
        normal_map.uv_map = uv_name
        normal_map.location = (x - 250, y - 600)
        tree.links.new(textures["normal"].outputs["Color"], normal_map.inputs["Color"])
        tree.links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])
    if "height" in textures and "normal" not in textures:
        bump = tree.nodes.new("ShaderNodeBump")
        bump.location = (x - 250, y - 600)
        bump.inputs["Distance"].default_value = bump_distance
        tree.links.new(textures["height"].outputs["Color"], bump.inputs["Height"])
        tree.links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
    elif "height" in textures:
        output = next(n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL')
        displacement = tree.nodes.new("ShaderNodeDisplacement")
        displacement.location = (output.location.x, output.location.y - 250)
        displacement.inputs["Midlevel"].default_value = 0.5
        displacement.inputs["Scale"].default_value = bump_distance
        tree.links.new(textures["height"].outputs["Color"], displacement.inputs["Height"])
        tree.links.new(displacement.outputs["Displacement"], output.inputs["Displacement"])
    if "opacity" in textures and hasattr(material, "blend_method"):
        material.blend_method = 'HASHED'  # EEVEE shows alpha only when the material blends
    obj.data.materials.append(material)
    return len(obj.data.materials) - 1


def bump_distance(result):
    """The Bump node's distance for a baked height map: a hundredth of the sample's width on the
    object (the sample spans diagonal / scale), a relief that reads as surface texture, not shape."""
    extent = np.ptp(result.vertices, axis=0)
    scale = result.stats.get("scale") or core.limits.DEFAULT_SCALE
    return float(0.01 * np.linalg.norm(extent) / scale)


def finish(context, job, result, baked):
    """Writes a finished run into the scene (main thread): replaces the previous result, makes the
    result object and, when baked, the image and the material slot. Returns (object, stats dict)."""
    obj = bpy.data.objects.get(job.object_name)
    if obj is None:
        raise ValueError(f"the object {job.object_name!r} was removed while SurfSynth was running")
    files = None
    if isinstance(baked, dict):  # a material's maps: written before anything in the scene changes
        files = write_baked_map_files(obj, baked, job.material, job.options["bake_directory"])
    remove_previous_result(obj)
    t = time.perf_counter()
    new, seconds_attribute = create_result_object(context, obj, result)
    info = {"seconds_attribute": seconds_attribute, "seconds_result_object": time.perf_counter() - t,
            "object": new.name, "notes": [*job.notes, *result.stats.get("notes", [])],
            "warnings": list(result.stats.get("warnings", []))}
    if baked is not None:
        t = time.perf_counter()
        uv_name = job.bake_target["uv_name"]
        if isinstance(baked, dict):  # a material: one PNG and one image per map
            written = load_baked_maps(obj, files)
            info["baked_maps"] = {name: {"image": image.name, "path": path, "bits": bits,
                                         "channels": int(baked[name].shape[2]),
                                         "size": [int(baked[name].shape[1]), int(baked[name].shape[0])]}
                                  for name, (image, path, bits) in written.items()}
            image, path, _ = written["base_color"]
            info["baked_image"], info["baked_path"] = image.name, path
            images = {name: image for name, (image, _, _) in written.items()}
        else:
            image = write_baked_image(obj, baked, job.options["bake_directory"])
            info["baked_image"] = image.name
            info["baked_path"] = bpy.path.abspath(image.filepath_raw) if image.filepath_raw else None
            images = {"base_color": image}
        info["seconds_baked_image"] = time.perf_counter() - t
        info["baked_slot"] = add_baked_material(obj, images, uv_name, bump_distance(result))
        info["added_uv_map"] = job.added_uv_map
    return new, info
