"""The bake target, the original's UV map (Smart UV Project adds one when it has none, and the mesh's
selection and hidden state are put back after it).
"""
import math

import bpy
import numpy as np

from .mesh_reading import evaluated_triangles


UV_MAP_NAME = "SurfSynthUV"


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
