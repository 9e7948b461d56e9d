"""Bakes a room lit by an area light just under its ceiling, with a box standing below the light
whose shadow ray visibility is off, and reports the corner values the test compares: the ceiling
right above the light and around it, the floor under the box and around it.

Neither casts a shadow in Cycles: the ceiling above the light is lit by the floor's light, and the
box's floor is lit as if the box were not there. Arguments: none (the scene is built here)."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "blend_fixtures"))
import fixture_lib as fx  # noqa: E402

LIGHT_SIZE = 1.0
BOX_HALF = 0.4

scene = fx.new_scene(1, 1)
white = fx.lit_room(step=0.1)
light_data = bpy.data.lights.new("Panel", 'AREA')
light_data.energy, light_data.size = 200.0, LIGHT_SIZE
light = bpy.data.objects.new("Panel", light_data)
light.location = (0.0, 0.0, 2.45)  # facing down (-Z), 5 cm under the ceiling
scene.collection.objects.link(light)
box = fx.box_object("Ghost", (-BOX_HALF, -BOX_HALF, 0.0), (BOX_HALF, BOX_HALF, 0.6), 0.1, white)
box.visible_shadow = False

util.load_addon()
scene.animrad.tolerance = 0.01
scene.animrad.compact_storage = False  # the test reads radiosity_NNNN: every frame as it is
outcome = sorted(bpy.ops.radiosity.bake())

room = bpy.data.objects["Room"].data
values = np.array(util.rgb_values(room.attributes["radiosity_0001"])).reshape(-1, 3).mean(axis=1)
corner_vertices = np.array([loop.vertex_index for loop in room.loops])
positions = np.array([v.co[:] for v in room.vertices])[corner_vertices]
radius = np.hypot(positions[:, 0], positions[:, 1])
ceiling, floor = positions[:, 2] > 2.49, positions[:, 2] < 0.01


def mean_of(selection):
    return float(values[selection].mean())


util.emit({
    "outcome": outcome,
    "ceiling_above_light": mean_of(ceiling & (radius < 0.3 * LIGHT_SIZE)),
    "ceiling_around_light": mean_of(ceiling & (radius > 0.7 * LIGHT_SIZE) & (radius < 1.0 * LIGHT_SIZE)),
    "floor_under_box": mean_of(floor & (np.abs(positions[:, 0]) < 0.5 * BOX_HALF) & (np.abs(positions[:, 1]) < 0.5 * BOX_HALF)),
    "floor_around_box": mean_of(floor & (radius > 1.5 * BOX_HALF) & (radius < 2.5 * BOX_HALF)),
})
