"""sky_room.blend: a 3 x 3 x 2.5 m room "Room" (Diffuse BSDF, white) with a window in its +x wall,
lit by nothing but a uniform pale blue sky (the world's Background), with a box "Block" on the
floor in the light that comes in. Frames 1..2: the sky's strength goes from 1 to 2 (linear keys),
so frame 2 is frame 1 times two. Outside, the room's walls and the ground "Ground" (a 12 m
square just under the floor) are lit by the sky too.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

ROOM_STEP = 0.25  # m: the room's faces
GROUND_STEP = 1.0  # m: the ground's faces

scene = fx.new_scene(1, 2)
fx.window_room(ROOM_STEP, GROUND_STEP)

background = scene.world.node_tree.nodes["Background"]
background.inputs["Color"].default_value = (0.5, 0.7, 1.0, 1.0)
fx.keyframe_socket(background.inputs["Strength"], 1, 1.0, 'LINEAR')
fx.keyframe_socket(background.inputs["Strength"], 2, 2.0, 'LINEAR')
fx.add_camera((-1.3, -1.3, 1.8), (1.0, 0.5, 0.6))
fx.save(fx.output_path())
