"""Prints the emission color (RGB) of an object's first material in each given frame, as the
animation system evaluates it. Arguments: OBJECT FRAME [FRAME ...]."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

name, *frames = util.arguments()
material = bpy.data.objects[name].active_material
bsdf = material.node_tree.nodes["Principled BSDF"]
color_socket = bsdf.inputs.get("Emission Color") or bsdf.inputs["Emission"]
colors = {}
for frame in map(int, frames):
    bpy.context.scene.frame_set(frame)
    colors[frame] = list(color_socket.default_value)[:3]
util.emit(colors)
