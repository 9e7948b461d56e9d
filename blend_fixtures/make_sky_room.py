"""sky_room.blend: a 3 x 3 x 2.5 m room "Room" (Diffuse BSDF, white) with a window in its +x wall,
lit by nothing but a uniform pale blue sky (the world's Background), with a box "Block" on the
floor in the light that comes in. Frames 1..2: the sky's strength goes from 1 to 2 (linear keys),
so frame 2 is frame 1 times two. Outside, the room's walls and the ground "Ground" (a 12 m
square just under the floor) are lit by the sky too.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

scene = fx.new_scene(1, 2)
white, gray = fx.diffuse("White", fx.WHITE), fx.diffuse("Gray", (0.3, 0.3, 0.3))
room = fx.MeshBuilder()
# Side (0, 1) is the +x wall; its opening is in its (y, z) coordinates.
room.box((-1.5, -1.5, 0.0), (1.5, 1.5, 2.5), 0.25, inward=True, holes={(0, 1): (-0.75, 0.75, 0.75, 1.75)})
room.to_object("Room", [white])
fx.box_object("Block", (-0.2, -0.3, 0.0), (0.4, 0.3, 0.5), 0.1, white)
ground = fx.MeshBuilder()
ground.plane(2, -0.01, 1, fx.subdivide(-6.0, 6.0, 1.0), fx.subdivide(-6.0, 6.0, 1.0))
ground.to_object("Ground", [gray])

background = scene.world.node_tree.nodes["Background"]
background.inputs["Color"].default_value = (0.5, 0.7, 1.0, 1.0)
fx.keyframe_socket(background.inputs["Strength"], 1, 1.0, 'LINEAR')
fx.keyframe_socket(background.inputs["Strength"], 2, 2.0, 'LINEAR')
fx.add_camera((-1.3, -1.3, 1.8), (1.0, 0.5, 0.6))
fx.save(fx.output_path())
