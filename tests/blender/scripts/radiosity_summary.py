"""Prints, for every mesh object, its attributes (domain, type) and a summary of every
radiosity_NNNN attribute (finite, per-channel min/max/mean), plus the scene's frame range and the
object's modifiers. Arguments: none."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

scene = bpy.context.scene
objects = {}
for obj in scene.objects:
    if obj.type != "MESH":
        continue
    mesh = obj.data
    objects[obj.name] = {
        "corners": len(mesh.loops),
        "attributes": {a.name: {"domain": a.domain, "data_type": a.data_type} for a in mesh.attributes},
        "radiosity": {name: util.summary(util.rgb_values(mesh.attributes[name]))
                      for name in util.radiosity_attributes(mesh)},
        "modifiers": [{"name": m.name, "type": m.type} for m in obj.modifiers],
    }
util.emit({"frame_range": [scene.frame_start, scene.frame_end], "objects": objects,
           "addon_loaded": util.addon_loaded()})
