"""Bakes a floor under a light (TYPE: POINT, or AREA, a 0.2 square facing down) with a black box
between them and reports the floor's baked values per corner (radiosity_0001, RGB flattened) with
each corner's position. MODE "off": the light's Cast Shadow is off (Cycles then lights the floor as
if nothing stood in the way); "on": it is on; "hidden": it is on and the box does not render. The
box reflects nothing, so the floor's light is the lamp's alone. Arguments: TYPE MODE."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "blend_fixtures"))
import fixture_lib as fx  # noqa: E402

light_type, mode = util.arguments()
scene = fx.new_scene(1, 1)
floor = fx.MeshBuilder()
floor.plane(2, 0.0, 1, fx.subdivide(-2.0, 2.0, 0.25), fx.subdivide(-2.0, 2.0, 0.25))
floor.to_object("Floor", [fx.diffuse("Grey", (0.5, 0.5, 0.5))])
box = fx.box_object("Box", (-0.5, -0.5, 0.8), (0.5, 0.5, 1.2), 0.25, fx.diffuse("Black", (0.0, 0.0, 0.0)))
box.hide_render = mode == "hidden"
lamp = bpy.data.lights.new("Lamp", light_type)
lamp.energy = 500.0
if light_type == 'AREA':
    lamp.size = 0.2
else:
    lamp.shadow_soft_size = 0.0
if hasattr(lamp.cycles, "cast_shadow"):  # Light.use_shadow since Blender 4.2
    lamp.cycles.cast_shadow = mode != "off"
else:
    lamp.use_shadow = mode != "off"
lamp_object = bpy.data.objects.new("Lamp", lamp)
lamp_object.location = (0.2, 0.1, 2.0)
scene.collection.objects.link(lamp_object)

util.load_addon()
scene.animrad.tolerance = 1e-4
scene.animrad.compact_storage = False  # the test reads radiosity_NNNN: every frame as it is
outcome = sorted(bpy.ops.radiosity.bake())
mesh = bpy.data.objects["Floor"].data
corner_vertices = [loop.vertex_index for loop in mesh.loops]
positions = np.array([v.co[:] for v in mesh.vertices])[corner_vertices]
util.emit({"outcome": outcome, "values": util.rgb_values(mesh.attributes["radiosity_0001"]),
           "positions": positions.tolist()})
