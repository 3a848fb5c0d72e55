"""The sidebar panel: 3D View > Sidebar (N) > SurfSynth."""
import bpy

from . import operators, samples, scene_results, synthesis_job
from .unavailable import SidebarPanel

EXACT_SEARCH_SLOW_ABOVE = 256  # px of the prepared sample: the exact searches' time grows with its area


def _format_seconds(seconds):
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


class SURFSYNTH_PT_main(SidebarPanel, bpy.types.Panel):
    bl_idname = "SURFSYNTH_PT_main"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.surfsynth

        layout.prop(settings, "sample_kind")
        if settings.sample_kind == "IMAGE":
            layout.template_ID(settings, "sample_image", open="image.open")
            if settings.sample_image is None:
                layout.prop(settings, "sample_path", text="File")
        elif settings.sample_kind == "MATERIAL_FOLDER":
            layout.prop(settings, "material_folder", text="Folder")
            layout.prop(settings, "normal_convention")
        else:
            layout.prop(settings, "source_material", text="Material")
        if settings.sample_kind != "IMAGE":
            layout.prop(settings, "height_weight")
        layout.prop(settings, "max_size", text="Max Size")

        column = layout.column(align=True)
        column.prop(settings, "levels")
        row = column.row(align=True)
        row.active = settings.sample_width == 0
        row.prop(settings, "scale")
        row = column.row(align=True)
        row.use_property_split = False  # the name inside the field: "Sample Width" does not fit the label column
        row.prop(settings, "sample_width")
        column.prop(settings, "seed")
        layout.prop(settings, "search")
        layout.prop(settings, "sampling")
        column = layout.column(align=True)
        column.prop(settings, "features", text="Creases")  # short labels: the label column is narrow
        row = column.row(align=True)
        row.active = settings.features == "AUTO"
        row.prop(settings, "feature_angle", text="Angle")

        layout.separator()
        layout.prop(settings, "hide_original")
        layout.prop(settings, "bake")
        column = layout.column(align=True)
        column.active = settings.bake
        column.prop(settings, "bake_mode", text="Mode")
        column.prop(settings, "bake_size")
        column.prop(settings, "bake_margin")
        column.prop(settings, "bake_directory")

        layout.separator()
        running = next(iter(operators._active_runs), None)
        if running is not None:
            box = layout.box()
            box.label(text=f"Running {running.status}", icon='SORTTIME')
            box.label(text="ESC cancels")
            return
        self.draw_estimate(context, layout.box(), settings)
        row = layout.row()
        row.scale_y = 1.4
        row.operator(operators.SURFSYNTH_OT_synthesize.bl_idname, icon='TEXTURE')

    @staticmethod
    def draw_estimate(context, box, settings):
        obj = scene_results.target_object(context)
        if obj is None or obj.type != 'MESH':
            box.label(text="Estimate: pick a mesh and a sample", icon='INFO')
            return
        try:
            forecast = synthesis_job.estimate(obj, settings, samples.sample_dimensions(settings, obj))
        except (ValueError, TypeError, OSError) as exc:
            box.label(text=str(exc), icon='ERROR')
            return
        column = box.column(align=True)
        column.label(text=f"About {forecast['finest_faces']:,} faces", icon='MESH_DATA')
        column.label(text=f"Base {forecast['base_faces']:,}, sample {forecast['sample_size']} px")
        column.label(text=f"About {_format_seconds(forecast['seconds'])}, {forecast['megabytes']:,.0f} MB",
                     icon='TIME')
        if settings.search != "coherent" and forecast["sample_size"] > EXACT_SEARCH_SLOW_ABOVE:
            column.label(text=f"Exact search: slow above {EXACT_SEARCH_SLOW_ABOVE} px", icon='ERROR')


classes = (SURFSYNTH_PT_main,)
