"""apartment.blend: the things a user's room holds, together, over frames 1..2 (issue 14's
combined fixture). A 5 x 4 x 2.6 m white room "Room" (Diffuse BSDF) with a window in its +x wall,
under a uniform pale blue sky (the world's Background) that also lights the ground "Ground"
outside; an emissive ceiling panel "Panel" (Emission, both sides emit); a single-plane table top
"Table" (open: lit on both sides); a textured rug "Rug" (a 32 x 24 sRGB checker on its UV map);
"Suzanne" under a Subdivision Surface modifier (level 1, as it renders); two collection instances
"ChairLeft", "ChairRight" of an excluded collection "Chair"; and a ball "Ball" rolling from
x = -1.5 to x = -0.5 between the two frames.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

TEXELS = (32, 24)
RUG_COLOURS = ((0.7, 0.15, 0.1), (0.85, 0.8, 0.6))  # as stored: sRGB-encoded bytes

scene = fx.new_scene(1, 2)
white, gray = fx.diffuse("White", fx.WHITE), fx.diffuse("Gray", (0.3, 0.3, 0.3))
room = fx.MeshBuilder()
# Side (0, 1) is the +x wall; its opening is in its (y, z) coordinates.
room.box((-2.5, -2.0, 0.0), (2.5, 2.0, 2.6), 0.25, inward=True, holes={(0, 1): (-1.0, 1.0, 0.8, 2.0)})
room.to_object("Room", [white])
ground = fx.MeshBuilder()
ground.plane(2, -0.01, 1, fx.subdivide(-7.0, 7.0, 1.0), fx.subdivide(-7.0, 7.0, 1.0))
ground.to_object("Ground", [gray])
background = scene.world.node_tree.nodes["Background"]
background.inputs["Color"].default_value = (0.5, 0.7, 1.0, 1.0)
background.inputs["Strength"].default_value = 1.0

fx.ceiling_panel("Panel", (-1.0, 0.0, 2.55), 0.8, 0.2, fx.emission("Lamp", (1.0, 0.95, 0.85), 8.0))
table = fx.MeshBuilder()
table.plane(2, 0.0, 1, fx.subdivide(-0.6, 0.6, 0.2), fx.subdivide(-0.4, 0.4, 0.2))
table.to_object("Table", [fx.diffuse("Wood", (0.6, 0.4, 0.25))], location=(-0.8, 0.2, 0.75))

rug_material = fx.textured_diffuse("Rug", *TEXELS, lambda row, column: RUG_COLOURS[(row // 4 + column // 4) % 2])
bpy.ops.mesh.primitive_grid_add(x_subdivisions=8, y_subdivisions=6, size=1.0, location=(0.6, 0.3, 0.005))
rug = bpy.context.object
rug.name = rug.data.name = "Rug"
rug.scale = (2.0, 1.5, 1.0)
rug.data.materials.append(rug_material)

bpy.ops.mesh.primitive_monkey_add(size=0.6, location=(1.2, -1.2, 0.35))
suzanne = bpy.context.object
suzanne.name = "Suzanne"
suzanne.data.materials.append(fx.diffuse("Green", (0.2, 0.5, 0.2)))
subdivision = suzanne.modifiers.new("Subdivision", 'SUBSURF')
subdivision.levels = subdivision.render_levels = 1

chair = bpy.data.collections.new("Chair")
scene.collection.children.link(chair)
bpy.context.view_layer.layer_collection.children["Chair"].exclude = True
oak = fx.diffuse("Oak", (0.5, 0.35, 0.2))
for name, lo, hi in (("Seat", (-0.22, -0.22, 0.42), (0.22, 0.22, 0.47)),
                     ("Back", (-0.22, 0.17, 0.47), (0.22, 0.22, 0.95)),
                     ("Legs", (-0.05, -0.05, 0.0), (0.05, 0.05, 0.42))):
    part = fx.box_object(name, lo, hi, 0.15, oak)
    for collection in list(part.users_collection):
        collection.objects.unlink(part)
    chair.objects.link(part)
for name, location, turn in (("ChairLeft", (-0.8, 0.9, 0.0), 3.14159), ("ChairRight", (-0.8, -0.5, 0.0), 0.0)):
    empty = bpy.data.objects.new(name, None)
    empty.instance_type, empty.instance_collection = 'COLLECTION', chair
    empty.location, empty.rotation_euler.z = location, turn
    scene.collection.objects.link(empty)

bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, radius=0.25, location=(-1.5, -1.2, 0.25))
ball = bpy.context.object
ball.name = "Ball"
ball.data.materials.append(fx.diffuse("Orange", (0.8, 0.4, 0.1)))
for frame, x in ((1, -1.5), (2, -0.5)):
    ball.location.x = x
    ball.keyframe_insert("location", index=0, frame=frame)

fx.add_camera((-2.3, -1.8, 1.8), (1.0, 0.5, 0.6))
fx.save(fx.output_path())
