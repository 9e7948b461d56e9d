"""Applies every mesh object's modifiers as they render (each shown where it renders, subdivision at
its render levels) and saves the open file as OUT: the same evaluated surfaces, now in the meshes.
Arguments: OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

(out_path,) = util.arguments()
applied = []
for obj in bpy.context.scene.objects:
    if obj.type != 'MESH' or not obj.modifiers:
        continue
    for modifier in obj.modifiers:
        modifier.show_viewport = modifier.show_render
        if modifier.type == 'SUBSURF':
            modifier.levels = modifier.render_levels
    with bpy.context.temp_override(object=obj, active_object=obj, selected_objects=[obj],
                                   selected_editable_objects=[obj]):
        for name in [modifier.name for modifier in obj.modifiers]:
            bpy.ops.object.modifier_apply(modifier=name)
    applied.append(obj.name)
bpy.ops.wm.save_as_mainfile(filepath=out_path)
util.emit({"applied": sorted(applied)})
