"""Writes a scene that bake.py must refuse: KIND "nan" (a valid floor plus an object "BrokenMesh"
with a NaN vertex coordinate) or "no_meshes" (only a camera and a light). Arguments: KIND OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

kind, out_path = util.arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.frame_start = scene.frame_end = 1
if kind == "nan":
    bpy.ops.mesh.primitive_plane_add(size=4.0)
    bpy.context.active_object.name = "Floor"
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.0, 1.0))
    broken = bpy.context.active_object
    broken.name = "BrokenMesh"
    broken.data.vertices[0].co.x = float("nan")
    bpy.ops.object.light_add(type="POINT", location=(0.0, 0.0, 3.0))
elif kind == "no_meshes":
    bpy.ops.object.camera_add(location=(0.0, -3.0, 1.0))
    bpy.ops.object.light_add(type="POINT", location=(0.0, 0.0, 3.0))
else:
    raise SystemExit(f"unknown kind {kind!r}")
bpy.ops.wm.save_as_mainfile(filepath=out_path)
util.emit({"kind": kind})
