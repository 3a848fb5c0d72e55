"""SurfSynth: grow an isotropic texture on a mesh surface from one sample photo.

Blender 4.2+ reads blender_manifest.toml (an extension, the native core in wheels/); Blender 3.4 -
4.1 read bl_info (a legacy add-on, the native core vendored in native/). Either way the core is
loaded from this add-on's own install only (core_loader.py)."""

bl_info = {
    "name": "SurfSynth",
    "author": "surfsynth contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > SurfSynth",
    "description": "Grow an isotropic texture on a mesh surface from one sample photo",
    "category": "Material",
}

import sys

import bpy

from . import core_loader

try:
    core_loader.load_core()
except ImportError as exc:  # no core for this Blender's platform or Python: say so, do not fail
    CORE_ERROR = str(exc)
else:
    CORE_ERROR = None

if CORE_ERROR is None:
    # The modules that know both bpy and the core, one job each, then Blender's classes.
    from . import defaults, colour, mesh_reading, samples, synthesis_job, bake_target, scene_results  # noqa: F401
    from . import operators, panels, properties

    classes = (*properties.classes, *operators.classes, *panels.classes)
else:
    from . import unavailable

    classes = unavailable.classes


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    if CORE_ERROR is None:
        properties.register()
    else:
        print(CORE_ERROR, file=sys.stderr)


def unregister():
    if CORE_ERROR is None:
        operators.cancel_running()
        properties.unregister()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
