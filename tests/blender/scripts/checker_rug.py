"""Saves the open textured.blend as OUT.blend with RugImage a checker of red and white texels
(Closest interpolation): every face of the rug then holds red and white texels alike, so each
face's mean is the same pink and only a display that multiplies the texture per pixel shows the
checker. Arguments: OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

RED, WHITE = (0.8, 0.1, 0.1, 1.0), (0.8, 0.8, 0.8, 1.0)  # as stored, like make_textured.py's

(output,) = util.arguments()
image = bpy.data.images["RugImage"]
width, height = image.size
pixels = []
for row in range(height):
    for column in range(width):
        pixels.extend(RED if (row + column) % 2 else WHITE)
image.pixels = pixels
image.pack()
tree = bpy.data.materials["Rug"].node_tree
next(node for node in tree.nodes if node.bl_idname == 'ShaderNodeTexImage').interpolation = 'Closest'
bpy.ops.wm.save_as_mainfile(filepath=output)
util.emit({"saved": output, "texels": [width, height]})
