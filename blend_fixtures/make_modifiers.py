"""modifiers.blend: the Cornell room (fixture_lib.cornell_room) holding objects whose
modifiers give them other corners than their meshes, as users keep them unapplied:

"Smooth" a box under Subdivision Surface (viewport level 1, render level 2), "Mirrored" a box
mirrored in x (Mirror), "Row" a box repeated three times (Array), "Rounded" a box with bevelled
edges (Bevel, shown in renders only), "Slab" a single plane made solid (Solidify), "Awning" a
tilted plane mirrored in x (open: lit on both sides), all white; "Light" the ceiling panel.
Frames 1..2: "Smooth" turns, so it moves under its modifier; the rest stands still.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 2)
white = fx.cornell_room()

smooth = fx.box_object("Smooth", (-0.25, -0.25, 0.0), (0.25, 0.25, 0.5), 0.5, white)
smooth.location = (0.4, 0.3, 0.0)
subdivision = smooth.modifiers.new("Subdivision", 'SUBSURF')
subdivision.levels, subdivision.render_levels = 1, 2
for frame, angle in ((1, 0.0), (2, 20.0)):
    smooth.rotation_euler.z = math.radians(angle)
    smooth.keyframe_insert("rotation_euler", index=2, frame=frame)

mirrored = fx.box_object("Mirrored", (0.2, -0.1, 0.0), (0.35, 0.1, 0.3), 0.15, white)
mirrored.location = (0.0, -0.5, 0.0)
mirrored.modifiers.new("Mirror", 'MIRROR')

row = fx.box_object("Row", (-0.08, -0.08, 0.0), (0.08, 0.08, 0.16), 0.16, white)
row.location = (-0.7, -0.6, 0.0)
array = row.modifiers.new("Array", 'ARRAY')
array.count = 3
array.relative_offset_displace = (0.0, 1.5, 0.0)

rounded = fx.box_object("Rounded", (-0.15, -0.15, 0.0), (0.15, 0.15, 0.3), 0.3, white)
rounded.location = (-0.4, 0.4, 0.0)
bevel = rounded.modifiers.new("Bevel", 'BEVEL')
bevel.width, bevel.segments = 0.04, 2
bevel.show_viewport = False  # kept for renders, as users do with costly modifiers

slab = fx.MeshBuilder()
slab.plane(2, 0.0, 1, fx.subdivide(-0.2, 0.2, 0.2), fx.subdivide(-0.2, 0.2, 0.2))
slab = slab.to_object("Slab", [white], location=(0.0, 0.2, 0.9))
solidify = slab.modifiers.new("Solidify", 'SOLIDIFY')
solidify.thickness = 0.05

awning = fx.MeshBuilder()
awning.plane(2, 0.0, -1, fx.subdivide(0.1, 0.5, 0.2), fx.subdivide(-0.2, 0.2, 0.2))
awning = awning.to_object("Awning", [white], location=(0.0, -0.2, 1.5))
awning.rotation_euler.y = math.radians(15.0)
awning.modifiers.new("Mirror", 'MIRROR')

fx.cornell_light()
fx.save(fx.output_path())
