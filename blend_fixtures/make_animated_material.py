"""animated_material.blend: the shared white room (without its floor) lit by a fixed ceiling "Lamp",
and a separate "Floor" whose material "FloorMaterial" has its base color keyed linearly from gray
(0.5, 0.5, 0.5) in frame 1 to red (0.8, 0.1, 0.1) in frame 10.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 10)
fx.lit_room(omit=[(2, -1)])
fx.static_lamp()
floor_material = fx.principled("FloorMaterial", fx.GRAY)
floor = fx.MeshBuilder()
floor.plane(2, 0.0, 1, fx.subdivide(-2.0, 2.0, 0.2), fx.subdivide(-2.0, 2.0, 0.2))
floor.to_object("Floor", [floor_material])
base_color = fx.principled_bsdf(floor_material).inputs["Base Color"]
for frame, color in ((1, (0.5, 0.5, 0.5, 1.0)), (10, (0.8, 0.1, 0.1, 1.0))):
    fx.keyframe_socket(base_color, frame, color, "LINEAR")
fx.save(fx.output_path())
