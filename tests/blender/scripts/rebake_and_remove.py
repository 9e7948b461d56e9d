"""With the add-on: bakes the open (baked) file again, then removes the bake from every object, and
reports after each which carriers and carrier meshes the file holds. Arguments: none."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

CARRIER_MARKER = "animrad_carrier_of"


def holdings():
    return {"carriers": sorted(o.name for o in bpy.data.objects if o.get(CARRIER_MARKER) is not None),
            "meshes": sorted(m.name for m in bpy.data.meshes if m.name.endswith(" Radiosity"))}


util.load_addon()
scene = bpy.context.scene
scene.animrad.tolerance = 0.05
result = {"rebake": sorted(bpy.ops.radiosity.bake()), "after_rebake": holdings()}
result["remove"] = sorted(bpy.ops.radiosity.remove_bake(selected_only=False))
result["after_remove"] = holdings()
result["modifiers"] = {o.name: [m.name for m in o.modifiers] for o in scene.objects if o.type == 'MESH'}
util.emit(result)
