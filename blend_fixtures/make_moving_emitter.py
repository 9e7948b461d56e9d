"""moving_emitter.blend: the shared white room with a table and an emissive panel "Lamp" that moves
linearly across the ceiling (x from -1.4 to 1.4) over frames 1..10.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 10)
white = fx.lit_room()
fx.box_object("Table", (-0.5, -0.4, 0.0), (0.5, 0.4, 0.75), 0.1, white)
lamp = fx.ceiling_panel("Lamp", (0.0, 0.0, 2.49), 0.6, 0.2,
                        fx.principled("LampEmission", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), 10.0))
for frame, x in ((1, -1.4), (10, 1.4)):
    lamp.location.x = x
    lamp.keyframe_insert("location", index=0, frame=frame)
fx.set_interpolation(lamp, "LINEAR")
fx.save(fx.output_path())
