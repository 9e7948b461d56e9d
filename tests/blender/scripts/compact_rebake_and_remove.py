"""With the add-on, on a file baked in compact storage: bakes it again with every frame stored as it
is, then in compact storage again, then removes the bake from every object; reports after each
the carriers the file holds, and which meshes hold per-frame or element attributes. Arguments:
none."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

CARRIER_MARKER = "animrad_carrier_of"


def holdings():
    return {"carriers": sorted(o.name for o in bpy.data.objects if o.get(CARRIER_MARKER) is not None),
            "carrier_meshes": sorted(m.name for m in bpy.data.meshes if " Radiosity" in m.name),
            "per_frame": sorted(m.name for m in bpy.data.meshes
                                if any(a.name.startswith("radiosity_0") for a in m.attributes)),
            "elements": sorted(m.name for m in bpy.data.meshes if "radiosity_element" in m.attributes)}


util.load_addon()
settings = bpy.context.scene.animrad
settings.tolerance = 0.05
result = {"before": holdings()}
settings.compact_storage = False
result["per_frame_bake"] = sorted(bpy.ops.radiosity.bake())
result["after_per_frame"] = holdings()
settings.compact_storage = True
result["compact_bake"] = sorted(bpy.ops.radiosity.bake())
result["after_compact"] = holdings()
result["remove"] = sorted(bpy.ops.radiosity.remove_bake(selected_only=False))
result["after_remove"] = holdings()
util.emit(result)
