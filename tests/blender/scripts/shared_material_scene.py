"""Builds a small scene whose baked and unbaked objects share materials, and writes a bake into it
through the add-on's write-back (constant radiance per object, no solve). Seen from the orthographic
camera: plane "Baked" (left half) and plane "Unbaked" (right half), both with the Emission material
"Glow"; out of view the baked "NoMaterial" (no material slot), "EmptySlot" (an empty slot) and
"NoNodes" (material "Plain" without nodes). Saves the unbaked scene to BEFORE and the baked one to
AFTER and prints the baked radiance per object. Arguments: BEFORE AFTER."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

GLOW = (0.1, 0.3, 0.5)
RADIANCE = {"Baked": (0.6, 0.2, 0.1), "NoMaterial": (0.3, 0.3, 0.3), "EmptySlot": (0.2, 0.2, 0.2),
            "NoNodes": (0.1, 0.4, 0.1), "UnusedNodes": (0.1, 0.1, 0.1), "Linked": (0.2, 0.1, 0.1)}

before_path, after_path = util.arguments()
library_path = os.path.join(os.path.dirname(before_path), "LIBRARY.blend")
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.data.materials.new("Library").use_fake_user = True
bpy.data.libraries.write(library_path, set(bpy.data.materials))
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
with bpy.data.libraries.load(library_path, link=True) as (source, target):
    target.materials = ["Library"]
scene.frame_start = scene.frame_end = scene.frame_current = 1

glow = bpy.data.materials.new("Glow")
glow.use_nodes = True
nodes = glow.node_tree.nodes
nodes.remove(nodes["Principled BSDF"])
emission = nodes.new("ShaderNodeEmission")
emission.inputs["Color"].default_value = GLOW + (1.0,)
glow.node_tree.links.new(emission.outputs["Emission"], nodes["Material Output"].inputs["Surface"])
plain = bpy.data.materials.new("Plain")
plain.diffuse_color = (0.2, 0.7, 0.2, 1.0)
unused = bpy.data.materials.new("Unused")
unused.use_nodes = True
unused.use_nodes = False


def plane(name, x, material):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new(name, mesh)
    obj.location.x = x
    scene.collection.objects.link(obj)
    if material != "none":
        mesh.materials.append(material)
    return obj


plane("Baked", -0.5, glow)
plane("Unbaked", 0.5, glow)
plane("NoMaterial", 5.0, "none")
plane("EmptySlot", 7.0, None)
plane("NoNodes", 9.0, plain)
plane("UnusedNodes", 11.0, unused)
plane("Linked", 13.0, target.materials[0])
camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
camera.data.type = "ORTHO"
camera.data.ortho_scale = 2.0
camera.location = (0.0, 0.0, 2.0)
scene.collection.objects.link(camera)
scene.camera = camera
bpy.ops.wm.save_as_mainfile(filepath=before_path)

addon = util.load_addon()
results = {name: {"radiosity": np.tile(np.array(rgb, dtype=np.float32), (1, 4, 1))} for name, rgb in RADIANCE.items()}
warnings = addon.writeback.write_results(scene, [1], results)
bpy.ops.wm.save_as_mainfile(filepath=after_path)
util.emit({"radiance": RADIANCE, "glow": GLOW, "warnings": warnings})
