"""Cancels a bake after its first shot the way the add-on's operator does (BakeJob: export, Esc ->
cancel(), the solve raises RadiosityCancelled, nothing is written back) and prints a snapshot of
everything a bake may touch, taken before and after. Arguments: none (bakes the open file)."""

import hashlib
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


def attribute_digest(attribute):
    """A digest of an attribute's values (colors, or whatever its single value property is)."""
    key = "color" if attribute.data_type in ("FLOAT_COLOR", "BYTE_COLOR") else \
        "vector" if attribute.data_type in ("FLOAT_VECTOR", "FLOAT2") else "value"
    values = [tuple(getattr(item, key)) if key != "value" else item.value for item in attribute.data]
    return hashlib.sha256(repr(values).encode()).hexdigest()


def snapshot():
    scene = bpy.context.scene
    view_layer = bpy.context.view_layer
    state = {
        "frame": scene.frame_current,
        "view_transform": scene.view_settings.view_transform,
        "material_override": view_layer.material_override.name if view_layer.material_override else None,
        "data": {kind: sorted(item.name for item in getattr(bpy.data, kind))
                 for kind in ("objects", "meshes", "materials", "node_groups", "images")},
        "objects": {},
    }
    for obj in scene.objects:
        entry = {"modifiers": [(m.name, m.type) for m in obj.modifiers],
                 "materials": [slot.material.name if slot.material else None for slot in obj.material_slots]}
        if obj.type == "MESH":
            mesh = obj.data
            entry["attributes"] = {a.name: [a.domain, a.data_type, attribute_digest(a)] for a in mesh.attributes}
            entry["active_color"] = mesh.color_attributes.active_color.name if mesh.color_attributes.active_color \
                else None
            entry["render_color_index"] = mesh.color_attributes.render_color_index
        state["objects"][obj.name] = entry
    return state


addon = util.load_addon()
before = snapshot()
job = addon.bake_job.BakeJob(bpy.context, addon.bake_job.settings_from_scene(bpy.context.scene))
cancelled = False
try:
    job.export()
    job.cancel()  # Esc before the first progress report: the solve stops after one shot
    job.solve()
except addon.native.RadiosityCancelled:
    cancelled = True
finally:
    job.close()
util.emit({"cancelled": cancelled, "shots": job.progress[1], "before": before, "after": snapshot()})
