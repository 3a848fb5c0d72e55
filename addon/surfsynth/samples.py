"""The sample out of Blender (main thread): a picked image's pixels, an image file, a folder of material
maps, or the image textures of an object's material found through its node graph.
"""
import os

import bpy
import numpy as np

from .core_loader import load_core
from .colour import linear_to_srgb

core = load_core()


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


_dimension_cache = {}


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
