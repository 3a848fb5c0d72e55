"""What the add-on registers when this Blender cannot load its native core (no wheel for its
platform or Python): the reason, in the add-on's preferences and in the sidebar tab where the tools
would be, instead of a traceback when it is enabled."""
import textwrap

import bpy


def core_error():
    from . import CORE_ERROR

    return CORE_ERROR or ""


def draw_message(layout, width=70):
    box = layout.box()
    box.label(text="SurfSynth is not available in this Blender", icon='ERROR')
    for line in textwrap.wrap(core_error(), width):
        box.label(text=line)


class SURFSYNTH_AP_unavailable(bpy.types.AddonPreferences):
    bl_idname = __package__

    def draw(self, context):
        draw_message(self.layout, 100)


class SidebarPanel:
    """Where SurfSynth's panels live: 3D View > Sidebar (N) > SurfSynth (panels.py's too)."""
    bl_label = "SurfSynth"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "SurfSynth"


class SURFSYNTH_PT_unavailable(SidebarPanel, bpy.types.Panel):
    bl_idname = "SURFSYNTH_PT_unavailable"

    def draw(self, context):
        draw_message(self.layout, 40)


classes = (SURFSYNTH_AP_unavailable, SURFSYNTH_PT_unavailable)
