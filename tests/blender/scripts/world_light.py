"""Bakes scenes lit by their world and reports what the test checks. Argument: the case.

  uniform      a tilted open plane (albedo ALBEDO) under a uniform world of colour COLOR whose
               strength is keyed 1 -> 3 over frames 1..2; reports each frame's front and back
               corner radiance;
  rendered     the same plane under a uniform world that Cycles renders (a Mix Shader of two
               Backgrounds, its strength keyed 1 -> 3): reports each frame's corner radiance, the
               mixed colour, and the data-blocks of the file before and after the bake;
  sky          the same plane under a Sky Texture (Nishita, sun disc on) whose sun climbs from 30
               to 50 degrees over frames 1..2: reports our mean corner radiance and Cycles' (its
               diffuse bake, SKY_SAMPLES samples) per frame, and the warnings;
  left-out     one bake per world the bake cannot read (one with a Light Path node) and one whose
               Diffuse ray visibility is off, each beside a lamp; reports the warnings and the
               plane's mean radiance;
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
OTHER_COLOR = (0.2, 0.9, 0.6)
MIX = 0.25  # of OTHER_COLOR
SKY_SAMPLES = 512
DATA_BLOCKS = ("scenes", "worlds", "objects", "cameras", "images", "materials", "node_groups")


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
    # storage_bound 0: every frame as it is, the radiosity_NNNN read below
    return sys.modules[util.ADDON_PACKAGE].bake_job.run_bake(bpy.context, tolerance=1e-6, ambient=False,
                                                             storage_bound=0.0, **options)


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


def data_blocks():
    return {name: sorted(block.name for block in getattr(bpy.data, name)) for name in DATA_BLOCKS}


def rendered():
    scene, world, background = new_scene()
    scene.frame_end = 2
    tree = world.node_tree
    other = tree.nodes.new("ShaderNodeBackground")
    other.inputs["Color"].default_value = (*OTHER_COLOR, 1.0)
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = MIX
    tree.links.new(background.outputs[0], mix.inputs[1])
    tree.links.new(other.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], tree.nodes["World Output"].inputs["Surface"])
    for frame, strength in ((1, 1.0), (2, 3.0)):
        for node in (background, other):
            node.inputs["Strength"].default_value = strength
            node.inputs["Strength"].keyframe_insert("default_value", frame=frame)
    before = data_blocks()
    report = bake()
    after = data_blocks()
    after["materials"] = [name for name in after["materials"] if name in before["materials"]]
    after["node_groups"] = [name for name in after["node_groups"] if name in before["node_groups"]]
    color = [(1 - MIX) * a + MIX * b for a, b in zip(COLOR, OTHER_COLOR)]
    return {"albedo": ALBEDO, "color": color, "strengths": [1.0, 3.0], "warnings": report.warnings,
            "before": before, "after": after,
            "front": [corner_values("radiosity_%04d" % f) for f in (1, 2)],
            "back": [corner_values("radiosity_back_%04d" % f) for f in (1, 2)]}


def sky():
    scene, world, background = new_scene()
    scene.frame_end = 2
    background.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    texture = world.node_tree.nodes.new("ShaderNodeTexSky")
    texture.sky_type = 'NISHITA'
    texture.sun_disc = True
    texture.sun_rotation = math.radians(110.0)
    world.node_tree.links.new(texture.outputs["Color"], background.inputs["Color"])
    for frame, elevation in ((1, 30.0), (2, 50.0)):
        texture.sun_elevation = math.radians(elevation)
        texture.keyframe_insert("sun_elevation", frame=frame)
    report = bake()
    sys.path.insert(0, os.path.join(util.repository(), "tools"))
    import cycles_bake
    plane = bpy.data.objects["Plane"]
    frames = []
    for frame in (1, 2):
        ours = cycles_bake.corner_attribute(plane, "radiosity_%04d" % frame)
        cycles = cycles_bake.bake_corners(["Plane"], frames=[frame], samples=SKY_SAMPLES)["Plane"][0]
        frames.append({"ours": ours.mean(axis=0).tolist(), "cycles": cycles.mean(axis=0).tolist()})
    return {"warnings": report.warnings, "frames": frames}


def left_out():
    def light_path(world, background):
        path = world.node_tree.nodes.new("ShaderNodeLightPath")
        world.node_tree.links.new(path.outputs["Is Camera Ray"], background.inputs["Strength"])

    def diffuse_rays_off(world, _background):
        world.cycles_visibility.diffuse = False

    cases = {}
    for name, change in (("light path", light_path), ("diffuse rays off", diffuse_rays_off)):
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
util.emit({"uniform": uniform, "rendered": rendered, "sky": sky, "left-out": left_out,
           "world-only": world_only}[case]())
