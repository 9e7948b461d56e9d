"""Renders the open file's camera view with ENGINE (CYCLES, EEVEE or WORKBENCH) at SIZE x SIZE
pixels to OUT (32-bit OpenEXR: linear, the view transform does not enter) and prints its mean RGB,
also of its left and right halves, with the file's view settings as the bake left them. With SWITCH
"off" the baked light's shared switch (the Value node "Baked Light" in the node group "Radiosity
Light") is set to 0 first, without the add-on. The objects named HIDE are left out of the render.
Eevee and Workbench need an OpenGL context: run them under xvfb-run.
Arguments: ENGINE SIZE SWITCH(on|off) OUT [HIDE ...]."""

import math
import os
import statistics
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

ENGINES = {"CYCLES": ("CYCLES",), "EEVEE": ("BLENDER_EEVEE_NEXT", "BLENDER_EEVEE"),  # 4.2+ names it _NEXT
           "WORKBENCH": ("BLENDER_WORKBENCH",)}

engine, size, switch, out_path, *hidden = util.arguments()
scene = bpy.context.scene
view_layer = bpy.context.view_layer
state = {"addon_loaded": util.addon_loaded(), "view_transform": scene.view_settings.view_transform,
         "material_override": view_layer.material_override.name if view_layer.material_override else None}
if switch == "off":
    bpy.data.node_groups["Radiosity Light"].nodes["Baked Light"].outputs[0].default_value = 0.0
for name in hidden:
    bpy.data.objects[name].hide_render = True
for name in ENGINES[engine]:
    try:
        scene.render.engine = name
        break
    except TypeError:
        continue
scene.cycles.samples = 16
scene.cycles.use_denoising = False
scene.eevee.taa_render_samples = 8
pixels = util.render_still(scene, size, out_path)
width = int(size)


def mean(columns):
    """Mean RGB over the pixels whose column is in columns."""
    chosen = [i for i in range(len(pixels) // 4) if i % width in columns]
    return [math.fsum(pixels[4 * i + c] for i in chosen) / len(chosen) for c in range(3)]


def median():
    """Median RGB over all pixels: what most of the image shows, whatever a few very bright edges
    (a lamp, the ceiling its back lights) do under each engine's own antialiasing."""
    return [statistics.median(pixels[c::4]) for c in range(3)]


state["mean"] = mean(range(width))
state["median"] = median()
state["left"], state["right"] = mean(range(width // 2)), mean(range(width // 2, width))
util.emit(state)
