"""cornell.blend: a static Cornell-like room, open at the front, lit by an emissive ceiling patch.

Objects: "Room" (white, with a red left wall and a green right wall as per-face material slots),
"ShortBox", "TallBox", "Light" (Emission shader, radiance (1, 0.85, 0.65) * 12). Frames 1..1.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 1)
white = fx.cornell_room()

short_box = fx.box_object("ShortBox", (-0.3, -0.3, 0.0), (0.3, 0.3, 0.6), 0.1, white)
short_box.location = (0.35, -0.3, 0.0)
short_box.rotation_euler = (0.0, 0.0, math.radians(-18.0))
tall_box = fx.box_object("TallBox", (-0.3, -0.3, 0.0), (0.3, 0.3, 1.2), 0.1, white)
tall_box.location = (-0.35, 0.35, 0.0)
tall_box.rotation_euler = (0.0, 0.0, math.radians(17.0))

fx.cornell_light()
fx.save(fx.output_path())
