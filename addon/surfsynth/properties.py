"""The settings of a run, stored on the scene (``scene.surfsynth``). Defaults come from the core."""
import math

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import defaults

DEFAULTS = defaults.core_defaults()

SAMPLING_DESCRIPTIONS = {
    "penalized": ("Penalized", "The paper's sampling: candidates far from the current match are penalized"),
    "greedy": ("Greedy", "Always the best-matching candidate, no penalty"),
}

SEARCH_DESCRIPTIONS = {
    "coherent": ("Coherent", "Copies whole patches of the sample, continuing the neighbours' copies: crisp and "
                             "fast (approximate)"),
    "fast": ("Exact (fast)", "The paper's penalized best match over every candidate of the sample, through a "
                             "filter-and-refine index: slow for samples above about 128-256 px"),
    "exhaustive": ("Exhaustive", "The same penalized best match as Exact (fast), by scanning every candidate: "
                                 "the slowest, for reference"),
}

SAMPLE_KINDS = [
    ("IMAGE", "Image", "One sample photo: the base colour is synthesized"),
    ("MATERIAL_FOLDER", "Material Folder",
     "A folder of aligned PBR maps (ambientCG or Poly Haven names: Color/diff, Roughness/rough, NormalGL/nor_gl, "
     "Displacement/disp, Metalness/metal, AmbientOcclusion/ao): every map is synthesized and baked"),
    ("OBJECT_MATERIAL", "Object's Material",
     "The image textures feeding a material's Principled BSDF (default: the object's active material): makes "
     "a tiling material seamless on this object"),
]

BAKE_MODE_DESCRIPTIONS = {
    "sample": ("Sample Pixels", "Read the sample's own pixels through each face's place in the sample: as crisp as "
                                "the sample photo"),
    "faces": ("Face Colours", "One flat colour per synthesized face, as the result object shows"),
}


def _items(modes, descriptions):
    return [(mode, *descriptions.get(mode, (mode.title(), mode))) for mode in modes]


def _sampling_items():
    return _items(DEFAULTS["sampling_modes"], SAMPLING_DESCRIPTIONS)


class SURFSYNTH_PG_settings(bpy.types.PropertyGroup):
    sample_image: PointerProperty(
        name="Sample", type=bpy.types.Image,
        description="The sample photo whose texture is grown on the surface (sRGB; isotropic textures work best)")
    sample_path: StringProperty(
        name="Sample File", subtype='FILE_PATH',
        description="Sample photo file, used when no sample image is picked")
    sample_kind: EnumProperty(name="Sample", items=SAMPLE_KINDS, default="IMAGE",
                              description="What the texture is grown from")
    material_folder: StringProperty(
        name="Material Folder", subtype='DIR_PATH',
        description="Folder holding the maps of one material (base colour required)")
    source_material: PointerProperty(
        name="Material", type=bpy.types.Material,
        description="The material whose image textures are the sample (empty: the object's active material)")
    normal_convention: EnumProperty(
        name="Normal Maps", default="AUTO",
        items=[("AUTO", "From Names", "The file names say it (NormalGL / nor_gl, NormalDX / nor_dx)"),
               ("GL", "OpenGL", "Green points up (Blender, ambientCG's NormalGL)"),
               ("DX", "DirectX", "Green points down (Unreal, ambientCG's NormalDX)")],
        description="The convention of a normal map whose name does not tell (e.g. *_Normal)")
    height_weight: FloatProperty(
        name="Height Weight", default=DEFAULTS["height_weight"], min=0.0, max=DEFAULTS["max_height_weight"], soft_max=4.0,
        description="How much the material's height map guides the matching, besides its base colour (0 = "
                    "colour only; 1 = as much as an average colour channel)")
    sample_width: FloatProperty(
        name="Sample Width", default=0.0, min=0.0, soft_max=10.0, subtype='DISTANCE', unit='LENGTH',
        description="How wide the sample is on the object, in scene units (the texel density as in other DCC "
                    "tools); 0 = use Scale instead")
    features: EnumProperty(
        name="Sharp Edges", default=DEFAULTS["features"].upper(),
        items=[("AUTO", "Auto",
                "Edges sharper than Feature Angle, and edges marked sharp or given a crease, stay sharp"),
               ("EDGES", "Marked", "Only edges marked sharp (Mark Sharp) or given an edge crease stay sharp"),
               ("OFF", "Off", "Every edge is rounded like the rest of the surface")],
        description="Feature lines kept sharp by the remeshing and the subdivision (hard-surface models): the "
                    "texture still runs across them")
    feature_angle: FloatProperty(
        name="Feature Angle", subtype='ANGLE', default=math.radians(DEFAULTS["feature_angle"]),
        min=math.radians(1.0), max=math.radians(179.0),
        description="Faces meeting at more than this angle make a sharp edge (lines too short or too ragged for "
                    "the remeshed base, as on scans, are left smooth)")
    levels: IntProperty(
        name="Levels", default=DEFAULTS["levels"], min=1, max=DEFAULTS["max_levels"], soft_max=6,
        description="Pyramid levels: each level has 4 times the faces of the one before")
    scale: FloatProperty(
        name="Scale", default=DEFAULTS["scale"], min=0.01, soft_min=0.5, soft_max=20.0,
        description="How many copies of the sample span the object's bounding-box diagonal "
                    "(larger = finer texture and more faces)")
    seed: IntProperty(name="Seed", default=DEFAULTS["seed"], min=0, description="Same seed, same texture")
    sampling: EnumProperty(name="Sampling", items=_sampling_items(), default=DEFAULTS["sampling"],
                           description="How a face picks its match among the sample's candidates")
    search: EnumProperty(
        name="Search", items=_items(DEFAULTS["search_modes"], SEARCH_DESCRIPTIONS), default=DEFAULTS["search"],
        description="How each face finds its match in the sample")
    max_size: IntProperty(
        name="Sample Size", default=DEFAULTS["max_size"], min=0, soft_max=2048, subtype='PIXEL',
        description="The sample is downsized to at most this many pixels per side for synthesis (0 = keep its "
                    "size). The exact searches are slow above about 128-256 px: their time grows with the "
                    "sample's area")
    hide_original: BoolProperty(
        name="Hide Original", default=True,
        description="Hide the original object in the viewport after a run, so the result (which lies on "
                    "the same surface) is seen alone; Alt+H shows it again")
    bake: BoolProperty(
        name="Bake", default=False,
        description="Also bake the texture into an image on this object's UV map (Smart UV Project adds one "
                    "if it has none) and show it in a new material slot")
    bake_mode: EnumProperty(
        name="Bake Mode", items=_items(DEFAULTS["bake_modes"], BAKE_MODE_DESCRIPTIONS), default=DEFAULTS["bake_mode"],
        description="What the baked image shows")
    bake_size: IntProperty(name="Resolution", default=DEFAULTS["bake_size"], min=16, max=DEFAULTS["max_bake_size"],
                           soft_max=8192, subtype='PIXEL', description="Width and height of the baked image")
    bake_margin: IntProperty(name="Margin", default=DEFAULTS["bake_margin"], min=0, max=DEFAULTS["max_bake_margin"], subtype='PIXEL',
                             description="Texels filled beyond the UV islands so that their borders show no seams")
    bake_directory: StringProperty(
        name="Folder", default="//textures/", subtype='DIR_PATH',
        description="Where the baked PNG is saved (relative to the .blend file; packed when the file is unsaved)")


classes = (SURFSYNTH_PG_settings,)


def register():
    bpy.types.Scene.surfsynth = PointerProperty(type=SURFSYNTH_PG_settings)


def unregister():
    del bpy.types.Scene.surfsynth
