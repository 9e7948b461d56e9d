"""With the add-on: bakes the open file in compact storage with the display's exact index limit
(writeback._EXACT_FLOAT_INDEX) lowered to LIMIT, as if the animation were far longer; reports the
bake's warnings and which meshes hold per-frame or element attributes. Arguments: LIMIT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

addon = util.load_addon()
addon.writeback._EXACT_FLOAT_INDEX = int(util.arguments()[0])
report = addon.bake_job.run_bake(bpy.context, tolerance=0.05, samples=8, storage_bound=0.002)
util.emit({"warnings": report.warnings,
           "baked": sorted(name for name, info in report.objects.items() if info["attributes"]),
           "per_frame": sorted(o.name for o in bpy.context.scene.objects if o.type == 'MESH'
                               and any(a.name.startswith("radiosity_0") for a in o.data.attributes)),
           "elements": sorted(o.name for o in bpy.context.scene.objects if o.type == 'MESH'
                              and "radiosity_element" in o.data.attributes)})
