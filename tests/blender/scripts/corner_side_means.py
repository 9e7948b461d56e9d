"""Mean RGB of OBJECT's radiosity_NNNN over the corners whose world-space vertex lies below and
above 0 along AXIS (x, y or z), for every radiosity attribute. Arguments: OBJECT AXIS."""

import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

name, axis = util.arguments()
obj = bpy.data.objects[name]
mesh = obj.data
component = "xyz".index(axis)
side = [(obj.matrix_world @ mesh.vertices[loop.vertex_index].co)[component] > 0.0 for loop in mesh.loops]
result = {}
for attribute_name in util.radiosity_attributes(mesh):
    rgb = util.rgb_values(mesh.attributes[attribute_name])
    means = {}
    for label, wanted in (("below", False), ("above", True)):
        corners = [c for c, above in enumerate(side) if above == wanted]
        means[label] = [math.fsum(rgb[3 * c + k] for c in corners) / len(corners) for k in range(3)]
    result[attribute_name] = means
util.emit(result)
