"""Reads blend_fixtures/textured.blend's floor as the bake exports it and reports, per face of
"Rug", its centre's x and the reflectance the export gives it, and the warnings. No arguments."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

util.load_addon()
export = sys.modules[util.ADDON_PACKAGE].export
steps = export.gather(bpy.context, [1])
try:
    while True:
        next(steps)
except StopIteration as finished:
    scene_data = finished.value
rug = next(mesh for mesh in scene_data.meshes if mesh.name == "Rug")
obj = bpy.data.objects["Rug"]
centres = [list(obj.matrix_world @ face.center) for face in obj.data.polygons]
util.emit({"centres": centres, "reflectance": np.asarray(rug.reflectance).reshape(-1, 3).tolist(),
           "warnings": scene_data.warnings})
