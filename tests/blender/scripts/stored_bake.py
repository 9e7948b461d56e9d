"""The open baked file's results as stored, per mesh object and frame (the carrier's attributes where
the object has one, else the mesh's), into VALUES.npz under OBJECT/ATTRIBUTE; and, per object and
frame, whether its display modifier shows them exactly, as the viewport evaluates the object and
with its modifiers set as they render, with the mean of each. Arguments: VALUES.npz."""

import os
import re
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

CARRIER_MARKER = "animrad_carrier_of"
BAKED = re.compile(r"radiosity_(back_)?\d{4}")  # the per-frame attributes, of fronts and backs


def colors(mesh, name):
    return np.array(util.rgb_values(mesh.attributes[name]), dtype=np.float32).reshape(-1, 3)


def displayed(obj):
    """The display attribute of the object as evaluated now, (C, 3)."""
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        return colors(mesh, "radiosity")
    finally:
        evaluated.to_mesh_clear()


def displayed_as_rendered(obj):
    """displayed() with every modifier shown where it renders and subdivision at render levels."""
    saved = [(m, m.show_viewport, getattr(m, "levels", None)) for m in obj.modifiers]
    for modifier, _shown, levels in saved:
        modifier.show_viewport = modifier.show_render
        if levels is not None:
            modifier.levels = modifier.render_levels
    try:
        return displayed(obj)
    finally:
        for modifier, shown, levels in saved:
            modifier.show_viewport = shown
            if levels is not None:
                modifier.levels = levels


def compare(shown, stored):
    return {"exact": shown.shape == stored.shape and bool(np.array_equal(shown, stored)),
            "mean": shown.mean(axis=0).tolist()}


(values_path,) = util.arguments()
values, objects = {}, {}
scene = bpy.context.scene
for obj in scene.objects:
    if obj.type != 'MESH' or "radiosity" not in obj.data.attributes or "Radiosity Display" not in obj.modifiers:
        continue  # not baked (a linked duplicate's mesh may hold another object's display attribute)
    display = obj.modifiers["Radiosity Display"]
    carrier = next((value for value in display.values() if isinstance(value, bpy.types.Object)), None)
    stored_in = carrier.data if carrier is not None else obj.data
    for name in [a.name for a in stored_in.attributes if BAKED.fullmatch(a.name)]:
        values["%s/%s" % (obj.name, name)] = colors(stored_in, name)
    report = objects[obj.name] = {
        "carrier": carrier.name if carrier is not None else None,
        "carrier_in_scene": carrier is not None and carrier.name in scene.objects,
        "modifiers": {m.name: {"show_viewport": m.show_viewport, "levels": getattr(m, "levels", None)}
                      for m in obj.modifiers},
        "frames": []}
    for frame in sorted(int(name[-4:]) for name in util.radiosity_attributes(stored_in)):  # the baked frames
        scene.frame_set(frame)
        stored = colors(stored_in, "radiosity_%04d" % frame)
        report["frames"].append({"stored_mean": stored.mean(axis=0).tolist(),
                                 "viewport": compare(displayed(obj), stored),
                                 "as_rendered": compare(displayed_as_rendered(obj), stored)})
np.savez(values_path, **values)
util.emit({"objects": objects,
           "carriers": sorted(o.name for o in bpy.data.objects if o.get(CARRIER_MARKER) is not None)})
