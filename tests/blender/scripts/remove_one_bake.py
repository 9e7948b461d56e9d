"""Removes the bake of the object NAME alone (Remove Bake with only it selected) and saves the file
as OUT.blend; reports for each mesh object whether it is still baked and keeps its display modifier.
Arguments: NAME OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

name, output = util.arguments()
addon = util.load_addon()
removed = addon.writeback.remove_bake([bpy.data.objects[name]])
state = {obj.name: {"baked": addon.writeback.is_baked(obj),
                    "display_modifier": obj.modifiers.get("Radiosity Display") is not None}
         for obj in bpy.context.scene.objects if obj.type == 'MESH'}
bpy.ops.wm.save_as_mainfile(filepath=output)
util.emit({"removed": removed, "objects": state})
