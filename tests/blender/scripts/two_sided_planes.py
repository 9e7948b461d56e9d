"""Bakes open planes lit only through their backs and reports the values the test compares with the
exact answer: a 1 x 1 emissive panel facing down at z = 2, a small "Leaf" facing down at z = 1
(its back faces the panel's front) and a 1 x 1 "Ceiling" facing down at z = 3 (its front faces the
panel's back), in empty black space; plus a closed cube, which keeps one side. Prints, per object,
its corner positions, front and back radiance (radiosity_0001, radiosity_back_0001) and whether
the bake made it two-sided. Arguments: none."""

import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

EMISSION_STRENGTH = 5.0
ALBEDO = 0.8

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.frame_start = scene.frame_end = 1


def diffuse(name, strength=0.0):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    shader = nodes.new('ShaderNodeEmission' if strength else 'ShaderNodeBsdfDiffuse')
    if strength:
        shader.inputs["Strength"].default_value = strength
    else:
        shader.inputs["Color"].default_value = (ALBEDO, ALBEDO, ALBEDO, 1.0)
    output = nodes.new('ShaderNodeOutputMaterial')
    material.node_tree.links.new(shader.outputs[0], output.inputs["Surface"])
    return material


def plane(name, size, height, material):
    bpy.ops.mesh.primitive_plane_add(size=size, location=(0.0, 0.0, height), rotation=(math.pi, 0.0, 0.0))
    obj = bpy.context.object  # facing down: the rotation turns +Z to -Z
    obj.name = name
    obj.data.materials.append(material)
    return obj


plane("Panel", 1.0, 2.0, diffuse("Glow", EMISSION_STRENGTH))
plane("Leaf", 0.1, 1.0, diffuse("LeafGray"))
plane("Ceiling", 1.0, 3.0, diffuse("CeilingGray"))
bpy.ops.mesh.primitive_cube_add(size=0.2, location=(3.0, 0.0, 0.0))
bpy.context.object.name = "Cube"
for obj in scene.objects:
    obj.data.transform(obj.matrix_world)  # world coordinates in the mesh, for the report
    obj.matrix_world.identity()

util.load_addon()
# storage_bound 0: every frame as it is, the radiosity_NNNN read below
report = sys.modules[util.ADDON_PACKAGE].bake_job.run_bake(bpy.context, tolerance=1e-6, ambient=False,
                                                           storage_bound=0.0)
result = {"emission": EMISSION_STRENGTH, "albedo": ALBEDO}
for name in ("Leaf", "Ceiling", "Cube"):
    mesh = bpy.data.objects[name].data
    corner_vertices = [loop.vertex_index for loop in mesh.loops]
    entry = {"positions": [list(mesh.vertices[v].co) for v in corner_vertices],
             "two_sided": report.objects[name]["two_sided"]}
    for key, attribute in (("front", "radiosity_0001"), ("back", "radiosity_back_0001")):
        if attribute in mesh.attributes:
            entry[key] = np.array(util.rgb_values(mesh.attributes[attribute])).reshape(-1, 3).tolist()
    result[name] = entry
util.emit(result)
