"""Renders textured.blend's rug from straight above with Cycles (an orthographic camera that sees
the whole 4 x 4 m rug and nothing else) at SIZE x SIZE pixels and SAMPLES samples, FILTER the pixel
filter width (a tiny one samples each pixel at its centre), and prints the linear RGB pixels, row
by row from the -y edge. With REFERENCE "reference" the Cycles settings are those of
tools/cycles_bake.py's references (32 diffuse bounces, no clamping, seed SEED), for the unbaked
file as the user has it. With TEXTURE "off" a baked file's materials show the baked light without
their texture (the Radiosity Light nodes' Uses Texture at 0: each face's mean colour, the display
before it multiplied the texture in). Arguments: SIZE SAMPLES FILTER REFERENCE(reference|plain)
SEED TEXTURE(on|off) OUT.exr."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools"))
import cycles_bake  # noqa: E402

size, samples, filter_width, reference, seed, texture, out_path = util.arguments()
scene = bpy.context.scene
if texture == "off":
    for material in bpy.data.materials:
        for node in material.node_tree.nodes if material.node_tree else []:
            if "Uses Texture" in node.inputs:
                node.inputs["Uses Texture"].default_value = 0.0
settings = {"render.engine": 'CYCLES', "cycles.samples": int(samples), "cycles.use_denoising": False}
if reference == "reference":
    settings = cycles_bake.bake_settings(samples, seed, cycles_bake.DEFAULT_BOUNCES)
settings["cycles.filter_width"] = float(filter_width)
camera_data = bpy.data.cameras.new("Above")
camera_data.type, camera_data.ortho_scale = 'ORTHO', 4.0
camera_data.clip_start, camera_data.clip_end = 0.01, 10.0
camera = bpy.data.objects.new("Above", camera_data)
camera.location = (0.0, 0.0, 2.0)  # under the ceiling panel, looking down (-z)
scene.collection.objects.link(camera)
scene.camera = camera
with cycles_bake.scene_settings(scene, settings):
    pixels = util.render_still(scene, size, out_path)
util.emit({"rgb": [pixels[i] for i in range(len(pixels)) if i % 4 != 3]})
