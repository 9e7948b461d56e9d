"""For every mesh object with radiosity_NNNN attributes and each given frame: evaluates the object
(its modifiers, e.g. the bake's Geometry Nodes display) and compares the evaluated attribute NAME
with the stored radiosity_NNNN of that frame. Arguments: NAME FRAME [FRAME ...]."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

display_name, *frames = util.arguments()
scene = bpy.context.scene
result = {"addon_loaded": util.addon_loaded(), "objects": {}}
for frame in map(int, frames):
    scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in scene.objects:
        if obj.type != "MESH" or not util.radiosity_attributes(obj.data):
            continue
        stored_name = f"{util.RADIOSITY_PREFIX}{frame:04d}"
        entry = {"stored": stored_name in obj.data.attributes}
        evaluated = obj.evaluated_get(depsgraph).data
        shown = evaluated.attributes.get(display_name)
        entry["found"] = shown is not None
        if shown is not None and entry["stored"]:
            entry["domain"] = shown.domain
            shown_values = util.rgb_values(shown)
            stored_values = util.rgb_values(obj.data.attributes[stored_name])
            entry["same_count"] = len(shown_values) == len(stored_values)
            entry["max_abs_diff"] = max((abs(a - b) for a, b in zip(shown_values, stored_values)), default=0.0)
            entry["mean"] = util.summary(shown_values)["mean"]
        result["objects"].setdefault(obj.name, {})[frame] = entry
util.emit(result)
