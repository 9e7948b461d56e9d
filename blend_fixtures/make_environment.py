"""environment.blend: an open scene under an environment image: a grey ground "Ground" (a 6 m
square, open, so lit on both sides) and a white cube "Cube" (Diffuse BSDFs) under a world whose
Background colour is an Environment Texture: a 64 x 32 sRGB image "Sky" (packed) of a blue sky
over a dark ground, with a bright warm patch 30 degrees above the image's +x horizon. A Mapping
node turns the image 90 degrees about z, so the patch shines from +y: the cube's +y side is the
bright one, its -x side lit by the sky alone.
"""

import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

WIDTH, HEIGHT = 64, 32

scene = fx.new_scene(1, 1)
ground = fx.MeshBuilder()
ground.plane(2, 0.0, 1, fx.subdivide(-3.0, 3.0, 0.25), fx.subdivide(-3.0, 3.0, 0.25))
ground.to_object("Ground", [fx.diffuse("Gray", (0.4, 0.4, 0.4))])
fx.box_object("Cube", (-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), 0.125, fx.diffuse("White", fx.WHITE))

image = bpy.data.images.new("Sky", WIDTH, HEIGHT, alpha=False)
pixels = []
for row in range(HEIGHT):  # row 0 is the nadir (Cycles: v = 1 - acos(z) / pi)
    elevation = math.pi * ((row + 0.5) / HEIGHT - 0.5)
    for column in range(WIDTH):
        azimuth = math.pi - 2.0 * math.pi * (column + 0.5) / WIDTH  # +x at the centre column
        if elevation < 0.0:
            color = (0.05, 0.04, 0.03)
        elif abs(azimuth) < 0.35 and abs(elevation - math.radians(30.0)) < 0.3:
            color = (1.0, 0.9, 0.7)
        else:
            color = (0.3, 0.45, 0.8)
        pixels.extend((*color, 1.0))
image.pixels = pixels
image.pack()

tree = scene.world.node_tree
background = tree.nodes["Background"]
background.inputs["Strength"].default_value = 2.0
environment = tree.nodes.new("ShaderNodeTexEnvironment")
environment.image = image
mapping = tree.nodes.new("ShaderNodeMapping")
mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(90.0))
coordinates = tree.nodes.new("ShaderNodeTexCoord")
tree.links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
tree.links.new(mapping.outputs["Vector"], environment.inputs["Vector"])
tree.links.new(environment.outputs["Color"], background.inputs["Color"])
fx.add_camera((3.0, -3.0, 2.2), (0.0, 0.0, 0.4))
fx.save(fx.output_path())
