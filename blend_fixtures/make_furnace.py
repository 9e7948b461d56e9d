"""furnace.blend: a closed cube room "Furnace" (2 m, walls facing inward, 8 x 8 quads per wall) whose
every face has base color 0.5 and white emission of strength 1. Energy balance L = E + rho L gives
the exact radiance E / (1 - rho) = 2.0 everywhere. Frames 1..2.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 2)
furnace = fx.principled("Furnace", (0.5, 0.5, 0.5), (1.0, 1.0, 1.0), 1.0)
fx.box_object("Furnace", (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), 0.25, furnace, inward=True)
fx.add_camera((0.0, 0.9, 0.0), (0.0, -1.0, 0.0))
fx.save(fx.output_path())
