"""A finished run written into the scene (main thread): the result object with its face-corner colour
attribute and material, the baked images and the original's baked material slot; what an earlier run
made for the same object is replaced, nothing else is touched. Bulk data moves only through
``foreach_set``.
"""
import math
import os
import shutil
import time

import bpy
import numpy as np

from .core_loader import load_core
from .colour import srgb_to_linear
from .mesh_reading import world_matrix

core = load_core()


RESULT_SUFFIX = ".surfsynth"


BAKED_SUFFIX = ".surfsynth.baked"


COLOR_ATTRIBUTE = "surfsynth"


SOURCE_KEY = "surfsynth_source"  # custom property naming the object a result or baked material belongs to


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
    matrix = world_matrix(obj)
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
