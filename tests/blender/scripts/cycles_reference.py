"""Builds a units cross-check scene and bakes Cycles' answer into the color attribute
"cycles_reference" of "Plane", then saves to OUT.

The scene: a 2 x 2 m Lambertian plane "Plane" (Diffuse BSDF, roughness 0, color 0.8, 10 x 10
quads, facing up) in empty black space under one source of kind KIND: point, spot, sun, area, or
panel (an emissive mesh facing down). Cycles bakes DIFFUSE with direct + indirect + color, which for
a Lambertian surface is its outgoing radiance rho * Irr / pi, at every vertex.
Arguments: KIND SAMPLES OUT."""

import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

REFERENCE = "cycles_reference"
ALBEDO = 0.8

kind, samples, out_path = util.arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.samples = int(samples)
scene.cycles.use_denoising = False
scene.cycles.use_adaptive_sampling = False  # it would stop at its noise threshold (1 %)
scene.frame_start = scene.frame_end = 1
world = bpy.data.worlds.new("Black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world


def link(obj):
    scene.collection.objects.link(obj)
    return obj


def add_light(light_type, location, rotation, **settings):
    light = bpy.data.lights.new(kind, light_type)
    for key, value in settings.items():
        setattr(light, key, value)
    obj = link(bpy.data.objects.new(kind, light))
    obj.location = location
    obj.rotation_euler = rotation
    return obj


def add_emissive_panel():
    material = bpy.data.materials.new("PanelEmission")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    shader = nodes.new("ShaderNodeEmission")
    shader.inputs["Color"].default_value = (1.0, 0.8, 0.6, 1.0)
    shader.inputs["Strength"].default_value = 5.0
    material.node_tree.links.new(shader.outputs["Emission"], nodes["Material Output"].inputs["Surface"])
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=3, y_subdivisions=3, size=0.6, location=(0.1, -0.1, 0.8))
    panel = bpy.context.active_object
    panel.name = "Panel"
    panel.rotation_euler = (math.pi, 0.0, 0.0)  # face down
    panel.data.materials.append(material)
    return panel


SOURCES = {
    "point": lambda: add_light("POINT", (0.3, 0.2, 1.5), (0, 0, 0), energy=100.0, shadow_soft_size=0.0),
    "spot": lambda: add_light("SPOT", (0.2, -0.1, 1.6), (math.radians(10), 0, 0), energy=200.0,
                              shadow_soft_size=0.0, spot_size=math.radians(70), spot_blend=0.3),
    "sun": lambda: add_light("SUN", (0, 0, 3), (math.radians(30), 0, math.radians(20)), energy=3.0, angle=0.0),
    "area": lambda: add_light("AREA", (0.1, 0.2, 1.0), (0, 0, 0), energy=40.0, shape="SQUARE", size=0.6),
    "panel": add_emissive_panel,
}
SOURCES[kind]()

material = bpy.data.materials.new("Lambert")
material.use_nodes = True
nodes = material.node_tree.nodes
nodes.remove(nodes["Principled BSDF"])
diffuse = nodes.new("ShaderNodeBsdfDiffuse")
diffuse.inputs["Color"].default_value = (ALBEDO, ALBEDO, ALBEDO, 1.0)
diffuse.inputs["Roughness"].default_value = 0.0
material.node_tree.links.new(diffuse.outputs["BSDF"], nodes["Material Output"].inputs["Surface"])
bpy.ops.mesh.primitive_grid_add(x_subdivisions=10, y_subdivisions=10, size=2.0)
plane = bpy.context.active_object
plane.name = "Plane"
plane.data.materials.append(material)
plane.data.color_attributes.new(REFERENCE, "FLOAT_COLOR", "CORNER")
plane.data.color_attributes.active_color = plane.data.color_attributes[REFERENCE]

bpy.ops.object.select_all(action="DESELECT")
plane.select_set(True)
bpy.context.view_layer.objects.active = plane
bpy.ops.object.bake(type="DIFFUSE", pass_filter={"DIRECT", "INDIRECT", "COLOR"}, target="VERTEX_COLORS")
bpy.ops.wm.save_as_mainfile(filepath=out_path)
util.emit({"reference": util.summary(util.rgb_values(plane.data.attributes[REFERENCE]))})
