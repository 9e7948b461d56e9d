"""linked.blend: the lit room of the animated fixtures with parts linked from a library file,
linked_library.blend, written beside it (a relative path, so the pair can move together): an object
"Crate" of the file whose mesh "CrateMesh" is the library's, and the library's object "Shelf" linked
into the scene as it is. The library's materials come with them. One frame.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

LIBRARY_NAME = "linked_library.blend"

output = fx.output_path()
library_path = os.path.join(os.path.dirname(os.path.abspath(output)), LIBRARY_NAME)

# The library: a crate's mesh and a shelf object, each with its own material.
fx.new_scene(1, 1)
fx.box_object("CrateSource", (-0.3, -0.3, 0.0), (0.3, 0.3, 0.6), 0.1, fx.diffuse("CrateWood", (0.5, 0.35, 0.2)))
bpy.data.objects["CrateSource"].data.name = "CrateMesh"
fx.box_object("Shelf", (1.2, -1.8, 0.0), (1.8, -1.2, 1.2), 0.1, fx.diffuse("ShelfGray", (0.4, 0.4, 0.4)))
fx.save(library_path)

# The file: the room and its lamp, local; the crate's mesh and the shelf from the library.
fx.new_scene(1, 1)
fx.lit_room()
fx.static_lamp()
with bpy.data.libraries.load(library_path, link=True, relative=True) as (source, target):
    target.meshes = ["CrateMesh"]
    target.objects = ["Shelf"]
crate = bpy.data.objects.new("Crate", bpy.data.meshes["CrateMesh"])
crate.location = (-0.5, 0.4, 0.0)
scene = bpy.context.scene
scene.collection.objects.link(crate)
scene.collection.objects.link(bpy.data.objects["Shelf"])
fx.save(output)
