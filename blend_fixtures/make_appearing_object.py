"""appearing_object.blend: the shared white room lit by a fixed ceiling "Lamp", and a box "Ghost"
whose hide_render is keyed: hidden in frames 1..5, rendered in frames 6..10.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 10)
white = fx.lit_room()
fx.static_lamp()
ghost = fx.box_object("Ghost", (-0.4, -0.4, 0.0), (0.4, 0.4, 0.8), 0.1, white)
ghost.location = (0.6, 0.2, 0.0)
for frame, hidden in ((1, True), (6, False)):
    ghost.hide_render = hidden
    ghost.keyframe_insert("hide_render", frame=frame)
fx.set_interpolation(ghost, "CONSTANT")
fx.save(fx.output_path())
