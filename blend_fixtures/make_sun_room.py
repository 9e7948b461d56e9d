"""sun_room.blend: the sky room's 3 x 3 x 2.5 m white room "Room" (Diffuse BSDF) with a window in its
+x wall and a box "Block" on the floor, lit by nothing but a Sky Texture (Nishita, its sun disc on):
the sun shines in through the window onto the floor and the box, the sky lights the rest. Frames
1..2: the sun climbs from 35 to 45 degrees (linear keys), so the sunlit patch moves towards the
window. Outside, the walls and the ground "Ground" take the sun and the sky too.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

SUN_ELEVATIONS = {1: 35.0, 2: 45.0}  # degrees, per frame
SUN_ROTATION = 90.0  # degrees: the sun stands over +x, in front of the window

ROOM_STEP = 0.25  # m: the room's faces
GROUND_STEP = 1.0  # m: the ground's faces

scene = fx.new_scene(1, 2)
fx.window_room(ROOM_STEP, GROUND_STEP)

tree = scene.world.node_tree
sky = tree.nodes.new("ShaderNodeTexSky")
sky.sky_type = 'NISHITA'
sky.sun_disc = True
sky.sun_rotation = math.radians(SUN_ROTATION)
background = tree.nodes["Background"]
background.inputs["Strength"].default_value = 1.0
tree.links.new(sky.outputs["Color"], background.inputs["Color"])
for frame, elevation in SUN_ELEVATIONS.items():
    sky.sun_elevation = math.radians(elevation)
    sky.keyframe_insert("sun_elevation", frame=frame)
fx.set_interpolation(scene.world.node_tree, 'LINEAR')
fx.add_camera((-1.3, -1.3, 1.8), (1.0, 0.5, 0.6))
fx.save(fx.output_path())
