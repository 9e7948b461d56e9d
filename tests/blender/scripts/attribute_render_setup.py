"""Prepares a baked file for a render that shows one object's display attribute as is. With
MATERIAL "own" the object gets our emission material reading ATTRIBUTE (and any view-layer material
override is removed); with "as-baked" the object keeps the materials the bake left (its own, with
the bake's light group). An orthographic camera
looks straight down from CAMERA_Z covering SIZE x SIZE metres around the origin; Cycles renders
emission only (no bounces) to 32-bit OpenEXR. Saves to OUT.
Arguments: MATERIAL OBJECT ATTRIBUTE CAMERA_Z SIZE OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


def show_attribute(obj, attribute_name):
    material = bpy.data.materials.new("ShowAttribute")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = attribute_name
    shader = nodes.new("ShaderNodeEmission")
    shader.inputs["Strength"].default_value = 1.0
    material.node_tree.links.new(attribute.outputs["Color"], shader.inputs["Color"])
    material.node_tree.links.new(shader.outputs["Emission"], nodes["Material Output"].inputs["Surface"])
    obj.data.materials.clear()
    obj.data.materials.append(material)


material_choice, name, attribute_name, camera_z, size, out_path = util.arguments()
scene = bpy.context.scene
if material_choice == "own":
    bpy.context.view_layer.material_override = None
    show_attribute(bpy.data.objects[name], attribute_name)
elif material_choice != "as-baked":
    raise SystemExit(f"unknown MATERIAL {material_choice!r}")

camera = bpy.data.objects.new("TopCamera", bpy.data.cameras.new("TopCamera"))
camera.data.type = "ORTHO"
camera.data.ortho_scale = float(size)
camera.location = (0.0, 0.0, float(camera_z))
camera.rotation_euler = (0.0, 0.0, 0.0)  # looking down -z
scene.collection.objects.link(camera)
scene.camera = camera

scene.render.engine = "CYCLES"
scene.cycles.samples = 16
scene.cycles.max_bounces = 0
scene.cycles.use_denoising = False
scene.cycles.filter_width = 0.01  # keep every sample inside its pixel
scene.render.resolution_x = scene.render.resolution_y = 40
scene.render.resolution_percentage = 100
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
bpy.ops.wm.save_as_mainfile(filepath=out_path)
util.emit({"addon_loaded": util.addon_loaded()})
