"""Reads blend_fixtures/textured.blend's floor as the bake exports it and reports, per face of
"Rug", its centre's x and the reflectance the export gives it, and the warnings. No arguments."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

util.load_addon()
scene_data = util.exported_scene([1])
rug = next(mesh for mesh in scene_data.meshes if mesh.name == "Rug")
obj = bpy.data.objects["Rug"]
centres = [list(obj.matrix_world @ face.center) for face in obj.data.polygons]
util.emit({"centres": centres, "reflectance": np.asarray(rug.reflectance).reshape(-1, 3).tolist(),
           "warnings": scene_data.warnings})
