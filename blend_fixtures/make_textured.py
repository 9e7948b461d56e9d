"""textured.blend: a 4 x 4 x 2.5 m white room "Room" (Diffuse BSDF) without its floor, on a floor
"Rug" (16 x 16 faces, Diffuse BSDF) whose colour is an Image Texture "RugImage" (64 x 32 sRGB,
packed, Linear interpolation) on the floor's UV map: its -x half red, its +x half white, the
boundary on a face edge. A ceiling panel "Light" (Emission) lights it. The walls and ceiling take
red light from the red half and white from the other, so where each face's colour comes from
shows on them; a bake with the image's average colour everywhere lights them evenly pink.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

WIDTH, HEIGHT = 64, 32
RED, WHITE = (0.8, 0.1, 0.1), (0.8, 0.8, 0.8)  # as stored: sRGB-encoded bytes

fx.new_scene(1, 1)
white = fx.diffuse("White", fx.WHITE)
room = fx.MeshBuilder()
room.box((-2.0, -2.0, 0.0), (2.0, 2.0, 2.5), 0.25, inward=True, omit=[(2, -1)])
room.to_object("Room", [white])

rug = fx.textured_diffuse("Rug", WIDTH, HEIGHT, lambda row, column: RED if column < WIDTH // 2 else WHITE)

bpy.ops.mesh.primitive_grid_add(x_subdivisions=16, y_subdivisions=16, size=4.0)  # UVs: the image once
floor = bpy.context.object
floor.name = floor.data.name = "Rug"
floor.data.materials.append(rug)

fx.ceiling_panel("Light", (0.0, 0.0, 2.49), 1.0, 0.25, fx.emission("Lamp", (1.0, 1.0, 1.0), 10.0))
fx.add_camera((1.9, -1.9, 2.0), (-0.5, 0.5, 0.6))
fx.save(fx.output_path())
