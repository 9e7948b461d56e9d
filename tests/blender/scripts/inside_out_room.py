"""Bakes small scenes built here and reports the bake's warnings about inside-out meshes: a room
made from a scaled default cube (faces pointing out) around a point light, the same room with its
normals flipped to face in, and an emissive closed sphere on its own. Arguments: none."""

import os
import sys

import bmesh
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


def build(kind):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if kind == "sphere":
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5)
        material = bpy.data.materials.new("Glow")
        material.use_nodes = True
        bsdf = material.node_tree.nodes["Principled BSDF"]
        (bsdf.inputs.get("Emission Color") or bsdf.inputs["Emission"]).default_value = (1, 1, 1, 1)
        if "Emission Strength" in bsdf.inputs:
            bsdf.inputs["Emission Strength"].default_value = 1.0
        bpy.context.object.data.materials.append(material)
        bpy.ops.mesh.primitive_plane_add(size=4, location=(0, 0, -1))
        return scene
    bpy.ops.mesh.primitive_cube_add(size=2)
    room = bpy.context.object
    room.name = "Room"
    room.scale = (3, 2, 1.5)
    if kind == "flipped":
        mesh = bmesh.new()
        mesh.from_mesh(room.data)
        bmesh.ops.reverse_faces(mesh, faces=mesh.faces)
        mesh.to_mesh(room.data)
    light = bpy.data.objects.new("Bulb", bpy.data.lights.new("Bulb", 'POINT'))
    light.data.energy = 100.0
    scene.collection.objects.link(light)
    return scene


util.load_addon()
warnings = {}
for kind in ("outward", "flipped", "sphere"):
    scene = build(kind)
    report = sys.modules[util.ADDON_PACKAGE].bake_job.run_bake(bpy.context, tolerance=0.05)
    warnings[kind] = [w for w in report.warnings if "pointing out" in w]
util.emit(warnings)
