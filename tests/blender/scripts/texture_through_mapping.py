"""Saves the open file as OUT.blend with the Image Texture of material MATERIAL read through an
identity Mapping node, which the add-on does not follow per face: it then counts the image as its
average colour everywhere, as it did before textures were read per face. Arguments: MATERIAL OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

material_name, output = util.arguments()
tree = bpy.data.materials[material_name].node_tree
texture = next(node for node in tree.nodes if node.bl_idname == 'ShaderNodeTexImage')
mapping, coordinates = tree.nodes.new('ShaderNodeMapping'), tree.nodes.new('ShaderNodeTexCoord')
tree.links.new(coordinates.outputs["UV"], mapping.inputs["Vector"])
tree.links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
bpy.ops.wm.save_as_mainfile(filepath=output)
util.emit({"saved": output})
