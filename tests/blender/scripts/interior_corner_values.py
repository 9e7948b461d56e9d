"""Prints the RGB values of the given color attributes of OBJECT at the corners whose vertex lies
strictly inside the mesh's x/y bounding box (edges of a bounded plane are left out).
Arguments: OBJECT ATTRIBUTE [ATTRIBUTE ...]."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

name, *attribute_names = util.arguments()
mesh = bpy.data.objects[name].data
xs = [v.co.x for v in mesh.vertices]
ys = [v.co.y for v in mesh.vertices]
margin = 1e-4


def interior(vertex):
    co = mesh.vertices[vertex].co
    return min(xs) + margin < co.x < max(xs) - margin and min(ys) + margin < co.y < max(ys) - margin


corners = [loop.index for loop in mesh.loops if interior(loop.vertex_index)]
values = {}
for attribute_name in attribute_names:
    attribute = mesh.attributes.get(attribute_name)
    if attribute is None:
        values[attribute_name] = None
        continue
    rgb = util.rgb_values(attribute)
    values[attribute_name] = [rgb[3 * c:3 * c + 3] for c in corners]
util.emit({"corners": corners, "values": values})
