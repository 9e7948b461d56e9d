"""What the display shows: for every baked mesh object (its display modifier) and each given frame,
evaluates the object and writes the evaluated display layers (radiosity, radiosity_back,
radiosity_light, radiosity_light_back, where present) to OUT.npz as float32 (corners, 3) arrays
named "OBJECT|LAYER|FRAME"; prints the frames, the objects and the carriers the file holds. Runs
without the add-on, as playback and renders do. Arguments: OUT.npz [FRAME ...] (default: the
scene's frame range)."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

LAYERS = ("radiosity", "radiosity_back", "radiosity_light", "radiosity_light_back")
CARRIER_MARKER = "animrad_carrier_of"

out, *frames = util.arguments()
scene = bpy.context.scene
frames = [int(f) for f in frames] or list(range(scene.frame_start, scene.frame_end + 1))
baked = [obj for obj in scene.objects if obj.type == 'MESH' and obj.modifiers.get("Radiosity Display") is not None]
arrays = {}
for frame in frames:
    scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in baked:
        evaluated = obj.evaluated_get(depsgraph).data
        for layer in LAYERS:
            attribute = evaluated.attributes.get(layer)
            if attribute is None:
                continue
            values = np.empty(len(attribute.data) * 4, dtype=np.float32)
            attribute.data.foreach_get("color", values)
            arrays["%s|%s|%d" % (obj.name, layer, frame)] = values.reshape(-1, 4)[:, :3]
np.savez(out, **arrays)
util.emit({"addon_loaded": util.addon_loaded(), "frames": frames, "objects": sorted(obj.name for obj in baked),
           "carriers": sorted(o.name for o in bpy.data.objects if o.get(CARRIER_MARKER) is not None)})
