"""door.blend: the paper's scene. An office (mesh "Office") lit by three emissive ceiling panels and
a living room (mesh "LivingRoom") lit only by a TV whose screen ("TV_Screen") shows a different
color every frame (40 keyed colors, constant interpolation). Between them a door ("Door", hinged at
its low-y edge on the living-room side) swings open into the living room over frames 1..40
(rotation about z keyed from 0 to -90 degrees). Walls of both rooms and the living-room furniture
are neutral gray, so the living room's color follows the TV's. About 20,000 faces. Frames 1..40.
"""

import colorsys
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

FRAMES = 40
STEP = 0.1
HEIGHT = 2.7
WALL = 0.05  # half the thickness of the wall between the rooms (the plane x = 0)
DOOR_Y = (-1.65, -0.75)
DOOR_TOP = 2.1


def tv_color(frame):
    """Hues spaced by the golden ratio: consecutive frames differ strongly, no two frames alike."""
    hue = ((frame - 1) * 0.618034) % 1.0
    return colorsys.hsv_to_rgb(hue, 0.85, 1.0)


fx.new_scene(1, FRAMES)
white = fx.principled("Wall", fx.WHITE)
gray = fx.principled("Furniture", fx.GRAY)
wood = fx.principled("Wood", (0.45, 0.3, 0.18))
door_hole = (DOOR_Y[0], DOOR_Y[1], 0.0, DOOR_TOP)

office = fx.MeshBuilder()
office.box((-4.0, -2.5, 0.0), (-WALL, 2.5, HEIGHT), STEP, inward=True, holes={(0, 1): door_hole})
# The opening through the wall (jambs, lintel, threshold), facing into the opening.
through_x = [-WALL, WALL]
door_z = fx.subdivide(0.0, DOOR_TOP, STEP)
door_y = fx.subdivide(DOOR_Y[0], DOOR_Y[1], STEP)
office.plane(1, DOOR_Y[0], 1, door_z, through_x)
office.plane(1, DOOR_Y[1], -1, door_z, through_x)
office.plane(2, DOOR_TOP, -1, through_x, door_y)
office.plane(2, 0.0, 1, through_x, door_y)
office.to_object("Office", [white])

living = fx.MeshBuilder()
living.box((WALL, -2.5, 0.0), (4.0, 2.5, HEIGHT), STEP, inward=True, holes={(0, -1): door_hole})
living.to_object("LivingRoom", [white])

office_light = fx.principled("OfficeLight", (0.8, 0.8, 0.8), (1.0, 0.9, 0.75), 8.0)
for index, (x, y) in enumerate(((-3.0, -1.2), (-2.0, 1.2), (-1.0, -1.2)), start=1):
    fx.ceiling_panel(f"OfficeLight{index}", (x, y, HEIGHT - 0.01), 0.6, 0.2, office_light)
fx.box_object("Desk", (-3.2, 0.8, 0.0), (-2.0, 1.6, 0.75), STEP, wood)
fx.box_object("Cabinet", (-3.9, -2.4, 0.0), (-3.4, -1.2, 1.8), STEP, wood)

fx.box_object("Sofa", (1.0, 1.6, 0.0), (3.0, 2.4, 0.8), STEP, gray)
fx.box_object("CoffeeTable", (1.6, 0.2, 0.0), (2.4, 1.0, 0.4), STEP, gray)
fx.box_object("TV_Body", (3.85, -0.3, 0.8), (3.97, 0.9, 1.55), STEP, fx.principled("TVBody", (0.05, 0.05, 0.05)))
screen_material = fx.principled("TVScreen", (0.02, 0.02, 0.02), tv_color(1), 6.0)
screen = fx.MeshBuilder()
screen.plane(0, 3.845, -1, fx.subdivide(-0.25, 0.85, STEP), fx.subdivide(0.85, 1.5, STEP))
screen.to_object("TV_Screen", [screen_material])
screen_color = fx.principled_emission_socket(fx.principled_bsdf(screen_material))
for frame in range(1, FRAMES + 1):
    fx.keyframe_socket(screen_color, frame, (*tv_color(frame), 1.0), "CONSTANT")

door = fx.box_object("Door", (-0.04, 0.005, 0.005), (0.0, DOOR_Y[1] - DOOR_Y[0] - 0.005, DOOR_TOP - 0.005),
                     STEP, wood)
door.location = (WALL, DOOR_Y[0], 0.0)
for frame, angle in ((1, 0.0), (FRAMES, -90.0)):
    door.rotation_euler.z = math.radians(angle)
    door.keyframe_insert("rotation_euler", index=2, frame=frame)

fx.add_camera((3.7, 2.3, 1.7), (0.0, -1.2, 1.0), lens=18.0)
fx.save(fx.output_path())
