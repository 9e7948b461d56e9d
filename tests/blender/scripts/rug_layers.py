"""Reports, for the open baked textured file, what the bake stored for the display: per object
its radiosity attributes and its display modifier's Incoming Light input; for "Rug" per corner
its face, its radiance and its incoming light (radiosity_0001, radiosity_light_0001) and the
reflectance the export gives each face; the Rug material's light group node (is Texture linked
from its Image Texture, Uses Texture). No arguments."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

def input_identifier(group, name):
    if hasattr(group, "interface"):  # Blender 4.0+
        return next(item.identifier for item in group.interface.items_tree if item.name == name)
    return group.inputs[name].identifier


objects = {}
for name in ("Rug", "Room"):
    obj = bpy.data.objects[name]
    modifier = obj.modifiers["Radiosity Display"]
    objects[name] = {"attributes": sorted(a.name for a in obj.data.attributes if a.name.startswith("radiosity")),
                     "incoming_light": bool(modifier[input_identifier(modifier.node_group, "Incoming Light")])}
rug = bpy.data.objects["Rug"].data
corner_face = np.zeros(len(rug.loops), dtype=np.int64)
for polygon in rug.polygons:
    corner_face[polygon.loop_start:polygon.loop_start + polygon.loop_total] = polygon.index
node = next(n for n in bpy.data.materials["Rug"].node_tree.nodes if n.bl_idname == 'ShaderNodeGroup')
texture_links = [link.from_node.bl_idname for link in node.inputs["Texture"].links]

util.load_addon()
scene_data = util.exported_scene([1])
reflectance = np.asarray(next(m for m in scene_data.meshes if m.name == "Rug").reflectance).reshape(-1, 3)
util.emit({"objects": objects, "corner_face": corner_face.tolist(),
           "radiance": util.rgb_values(rug.attributes["radiosity_0001"]),
           "incoming": util.rgb_values(rug.attributes["radiosity_light_0001"]),
           "reflectance": reflectance.tolist(), "texture_links": texture_links,
           "uses_texture": node.inputs["Uses Texture"].default_value})
