"""Inside Blender, for bench/storage.py, on the open baked file: the time to load it (again) and to
save a copy, the display's evaluation time per frame (24 frames spread over the animation, each
evaluated in turn as rendering an animation does), and with a window (no -b) the viewport's
playback rate in Solid mode over the first 24 frames. Writes
a JSON file, with the measured frames and, where the file stores every frame as it is, each
display layer's RMS level over all its frames and corners (what compact storage's bound is relative
to). Arguments: OUT.json SAVE_COPY.blend [PLAYBACK_SECONDS] (the playback: the viewport's Play, as a
user starts it, at the scene's frame rate with every frame drawn (sync "Play Every Frame"), the 24
frames in a loop for that long; the rate is counted after the first loop, which compiles the
shaders)."""
import json
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402

display_names = benchlib.addon_module("display_names")

MEASURED_FRAMES = 24  # evaluated, and played back: a second of animation
out, copy, *rest = sys.argv[sys.argv.index("--") + 1:]
playback_seconds = float(rest[0]) if rest else 0.0
path = bpy.data.filepath
result = {"file": path, "bytes": os.path.getsize(path)}

started = time.perf_counter()
bpy.ops.wm.open_mainfile(filepath=path)
result["load_seconds"] = time.perf_counter() - started
started = time.perf_counter()
bpy.ops.wm.save_as_mainfile(filepath=copy, copy=True)
result["save_seconds"] = time.perf_counter() - started
result["saved_bytes"] = os.path.getsize(copy)

scene = bpy.context.scene
every = list(range(scene.frame_start, scene.frame_end + 1))
result["frames"] = len(every)
frames = every[::max(1, len(every) // MEASURED_FRAMES)][:MEASURED_FRAMES]  # spread over the animation
scene.frame_set(frames[-1])
started = time.perf_counter()
for frame in frames:
    scene.frame_set(frame)  # evaluates every object: the display modifiers read the frame's light
result["evaluation_seconds_per_frame"] = (time.perf_counter() - started) / len(frames)
result["measured_frames"] = frames
result["levels"] = {}  # stored every frame as it is: each layer's RMS over all its frames and corners
for obj in scene.objects:
    if obj.type == 'MESH' and obj.modifiers.get("Radiosity Display") is not None:
        for layer in display_names.DISPLAY_LAYERS:
            stored = [obj.data.attributes.get(display_names.frame_attribute(layer, frame)) for frame in every]
            if all(attribute is not None for attribute in stored):
                squares = 0.0
                for attribute in stored:
                    values = np.empty(4 * len(attribute.data), dtype=np.float32)
                    attribute.data.foreach_get("color", values)
                    squares += float(np.sum(values.reshape(-1, 4)[:, :3].astype(np.float64) ** 2))
                result["levels"]["%s|%s" % (obj.name, layer)] = (squares / (3 * len(stored) * len(obj.data.loops))) ** 0.5
scene.frame_end = scene.frame_start + len(frames) - 1  # the playback's frames: its first ones


def finish():
    with open(out, "w", encoding="utf-8") as file:
        json.dump(result, file)
    bpy.ops.wm.quit_blender()


if bpy.app.background or playback_seconds <= 0:
    finish()
else:
    stamps = []

    def frame_changed(_scene, *_):
        stamps.append(time.perf_counter())

    def play():
        window = bpy.context.window_manager.windows[0]
        area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
        area.spaces[0].shading.type = 'SOLID'
        area.spaces[0].shading.color_type = 'VERTEX'  # "Attribute"
        region = next(r for r in area.regions if r.type == 'WINDOW')
        scene.sync_mode = 'NONE'  # every frame evaluated and drawn, none skipped to keep time
        bpy.app.handlers.frame_change_post.append(frame_changed)
        with bpy.context.temp_override(window=window, area=area, region=region):
            bpy.ops.screen.animation_play()
        bpy.app.timers.register(stop, first_interval=playback_seconds)

    def stop():
        with bpy.context.temp_override(window=bpy.context.window_manager.windows[0]):
            bpy.ops.screen.animation_cancel(restore_frame=True)
        played = stamps[len(frames):]  # after the first loop, if it ended (else all but the first frame)
        played = played if len(played) > 1 else stamps[1:]
        result["playback_fps"] = (len(played) - 1) / (played[-1] - played[0]) if len(played) > 1 else 0.0
        result["playback_frames"] = len(played)
        result["scene_fps"] = scene.render.fps / scene.render.fps_base
        finish()

    bpy.app.timers.register(play, first_interval=1.0)
