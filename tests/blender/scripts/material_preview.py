"""In a Blender with a window (run under Xvfb, without -b): renders the open file's camera view in
the first 3D viewport's Material Preview (with the scene's world, not the preview HDRI, and without
overlays) at SIZE x SIZE pixels to OUT (OpenEXR) and prints the mean and median RGB, then quits.
The objects named HIDE are hidden. Arguments: SIZE OUT [HIDE ...]."""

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
# The render waits for the window to draw Material Preview once: EEVEE Next (4.2+) renders the
# viewport black before that (measured on 4.3: all black even for a constant emission material;
# once the window has drawn, the render matches the Eevee render). It also waits for the shader
# compilation that this draw starts: 3.4 hangs when the viewport renders meanwhile (measured).
REDRAW_SECONDS = 0.5


def viewport():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def show():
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
    _window, area, _region = viewport()
    shading = area.spaces.active.shading
    shading.type = 'MATERIAL'
    shading.use_scene_world = True
    area.spaces.active.overlay.show_overlays = False
    area.spaces.active.region_3d.view_perspective = 'CAMERA'


def render():
    window, area, region = viewport()
    out_path = bpy.context.scene.render.filepath
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.render.opengl(write_still=True, view_context=True)
    image = bpy.data.images.load(out_path)
    pixels = array("f", bytes(4 * len(image.pixels)))
    image.pixels.foreach_get(pixels)
    util.emit({"shading": area.spaces.active.shading.type,
               "mean": [math.fsum(pixels[c::4]) / (len(pixels) // 4) for c in range(3)],
               "median": [statistics.median(pixels[c::4]) for c in range(3)]})


def steps():
    """Shows, then renders: yields the seconds to wait in between, while the window draws."""
    show()
    yield REDRAW_SECONDS
    while bpy.app.is_job_running('SHADER_COMPILATION'):
        yield REDRAW_SECONDS
    render()


_pending = steps()


def run():
    """The timer callback: the next step; quits after the last one."""
    try:
        return next(_pending)
    except StopIteration:
        pass
    except Exception:  # noqa: BLE001 - the test fails on the missing RESULT line and shows this
        traceback.print_exc()
    util.quit_blender()
    return None


bpy.app.timers.register(run, first_interval=WINDOW_READY_SECONDS)
