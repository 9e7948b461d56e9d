"""Writes the given corner color attributes of the given objects of the open file into OUT.npz
(tools/cycles_bake.py's format: NAME::ATTRIBUTE, RGB float32 (corners, 3)), for comparing a bake with
a Cycles reference read from the store. Arguments: OBJECTS ATTRIBUTES OUT.npz (comma-separated
names)."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

sys.path.insert(0, os.path.join(util.repository(), "tools"))
import cycles_bake  # noqa: E402

objects, attributes, output = util.arguments()
extras = {(name, attribute): cycles_bake.corner_attribute(bpy.data.objects[name], attribute)
          for name in objects.split(",") for attribute in attributes.split(",")}
cycles_bake.save(output, {}, [], extras)
util.emit({"written": output})
