"""Saves the open file as OUT.blend with every mesh that several objects share copied, so each
object has its own (Object > Relations > Make Single User > Object & Data). Arguments: OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

(output,) = util.arguments()
copied = []
for obj in bpy.context.scene.objects:
    if obj.type == 'MESH' and obj.data.users > 1:
        obj.data = obj.data.copy()
        copied.append(obj.name)
bpy.ops.wm.save_as_mainfile(filepath=output)
util.emit({"copied": copied})
