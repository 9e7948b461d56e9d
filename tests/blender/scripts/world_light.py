"""Bakes scenes lit by their world and reports what the test checks. Argument: the case.

  uniform      a tilted open plane (albedo ALBEDO) under a uniform world of colour COLOR whose
               strength is keyed 1 -> 3 over frames 1..2; reports each frame's front and back
               corner radiance;
  left-out     one bake per world the bake cannot read (a Sky Texture, a linked Strength, a Mix
               Shader) and one whose Diffuse ray visibility is off, each beside a lamp; reports the
               warnings and the plane's mean radiance;
  world-only   a plane under a uniform world and nothing else: the bake must not refuse it.
"""

import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

ALBEDO = 0.6
COLOR = (0.8, 0.5, 0.25)


def new_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start = scene.frame_end = 1
    material = bpy.data.materials.new("Gray")
    material.use_nodes = True
    material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (ALBEDO, ALBEDO, ALBEDO, 1.0)
    bpy.ops.mesh.primitive_plane_add(size=2.0, rotation=(math.radians(37.0), 0.0, math.radians(20.0)))
    bpy.context.object.name = "Plane"
    bpy.context.object.data.materials.append(material)
    world = bpy.data.worlds.new("Sky")
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (*COLOR, 1.0)
    scene.world = world
    return scene, world, background


def bake(**options):
    util.load_addon()
    return sys.modules[util.ADDON_PACKAGE].bake_job.run_bake(bpy.context, tolerance=1e-6, ambient=False, **options)


def corner_values(name):
    attribute = bpy.data.objects["Plane"].data.attributes.get(name)
    return None if attribute is None else np.array(util.rgb_values(attribute)).reshape(-1, 3).tolist()


def uniform():
    scene, _world, background = new_scene()
    scene.frame_end = 2
    for frame, strength in ((1, 1.0), (2, 3.0)):
        background.inputs["Strength"].default_value = strength
        background.inputs["Strength"].keyframe_insert("default_value", frame=frame)
    bake()
    return {"albedo": ALBEDO, "color": COLOR, "strengths": [1.0, 3.0],
            "front": [corner_values("radiosity_%04d" % f) for f in (1, 2)],
            "back": [corner_values("radiosity_back_%04d" % f) for f in (1, 2)]}


def left_out():
    def sky_texture(world, background):
        sky = world.node_tree.nodes.new("ShaderNodeTexSky")
        world.node_tree.links.new(sky.outputs["Color"], background.inputs["Color"])

    def linked_strength(world, background):
        value = world.node_tree.nodes.new("ShaderNodeValue")
        world.node_tree.links.new(value.outputs[0], background.inputs["Strength"])

    def mix_shader(world, background):
        mix = world.node_tree.nodes.new("ShaderNodeMixShader")
        output = world.node_tree.nodes["World Output"]
        world.node_tree.links.new(background.outputs[0], mix.inputs[1])
        world.node_tree.links.new(mix.outputs[0], output.inputs["Surface"])

    def diffuse_rays_off(world, _background):
        world.cycles_visibility.diffuse = False

    cases = {}
    for name, change in (("sky texture", sky_texture), ("linked strength", linked_strength),
                         ("mix shader", mix_shader), ("diffuse rays off", diffuse_rays_off)):
        _scene, world, background = new_scene()
        change(world, background)
        bpy.ops.object.light_add(type='POINT', location=(0.0, 0.0, 2.0))
        report = bake()
        cases[name] = {"warnings": report.warnings, "mean": float(np.mean(corner_values("radiosity_0001")))}
    return cases


def world_only():
    new_scene()
    report = bake()
    return {"warnings": report.warnings, "mean": float(np.mean(corner_values("radiosity_0001")))}


case = util.arguments()[0]
util.emit({"uniform": uniform, "left-out": left_out, "world-only": world_only}[case]())
