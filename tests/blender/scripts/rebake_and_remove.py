"""With the add-on: gives "Smooth" a Triangulate modifier after its display modifier, bakes the open
(baked) file again, then removes the bake from every object, and reports after each which carriers
and carrier meshes the file holds, and after the new bake Smooth's modifiers and whether its
carrier has the corners Smooth renders with. Arguments: none."""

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
scene.animrad.compact_storage = False  # the carriers it reports are the evaluated surface's
smooth = scene.objects["Smooth"]
smooth.modifiers.new("Triangulate", 'TRIANGULATE')
result = {"rebake": sorted(bpy.ops.radiosity.bake()), "after_rebake": holdings(),
          "smooth_modifiers": [m.name for m in smooth.modifiers]}
subdivision = smooth.modifiers["Subdivision"]
subdivision.levels = subdivision.render_levels
evaluated = smooth.evaluated_get(bpy.context.evaluated_depsgraph_get())
result["smooth_corners"] = len(evaluated.to_mesh().loops)
evaluated.to_mesh_clear()
result["carrier_corners"] = len(bpy.data.objects["Smooth Radiosity"].data.loops)
result["remove"] = sorted(bpy.ops.radiosity.remove_bake(selected_only=False))
result["after_remove"] = holdings()
result["modifiers"] = {o.name: [m.name for m in o.modifiers] for o in scene.objects if o.type == 'MESH'}
util.emit(result)
