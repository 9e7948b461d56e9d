"""In a Blender with a window (run under Xvfb, without -b): renders the open file's camera view in
the first 3D viewport's Material Preview (with the scene's world, not the preview HDRI) at SIZE x
SIZE pixels to OUT (OpenEXR) and prints the mean RGB, then quits. The objects named HIDE are
hidden. Arguments: SIZE OUT [HIDE ...]."""

import math
import os
import statistics
import sys
import traceback
from array import array

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

WINDOW_READY_SECONDS = 1.0


def render():
    size, out_path, *hidden = util.arguments()
    scene = bpy.context.scene
    for name in hidden:
        bpy.data.objects[name].hide_viewport = True
    scene.render.resolution_x = scene.render.resolution_y = int(size)
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = out_path
    scene.eevee.taa_samples = 8
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    shading = area.spaces.active.shading
    shading.type = 'MATERIAL'
    shading.use_scene_world = True
    area.spaces.active.region_3d.view_perspective = 'CAMERA'
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.render.opengl(write_still=True, view_context=True)
    image = bpy.data.images.load(out_path)
    pixels = array("f", bytes(4 * len(image.pixels)))
    image.pixels.foreach_get(pixels)
    util.emit({"shading": shading.type, "mean": [math.fsum(pixels[c::4]) / (len(pixels) // 4) for c in range(3)],
               "median": [statistics.median(pixels[c::4]) for c in range(3)]})


def run():
    try:
        render()
    except Exception:  # noqa: BLE001 - the test fails on the missing RESULT line and shows this
        traceback.print_exc()
    util.quit_blender()


bpy.app.timers.register(run, first_interval=WINDOW_READY_SECONDS)
