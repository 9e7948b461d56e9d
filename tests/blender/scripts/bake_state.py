"""Runs ACTIONS in order on the open file with the add-on loaded and prints the state after each:
every local material's nodes and links, every mesh object's bake attributes, modifiers and slots,
the node groups and materials of the file.
Actions: "state" (nothing), "rebake" (a bake with tolerance 0.05, 8 samples; the state then holds
its warnings), "remove-all",
"remove:NAME" (Remove Bake with only object NAME selected). The state also holds the view layer's
material override, the view transform and the Solid shading (light, color) of Workbench renders and
of the 3D viewports of each screen.
Arguments: ACTION [ACTION ...]."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402


def state(warnings):
    return {
        "bake_warnings": warnings,
        "material_override": getattr(bpy.context.view_layer.material_override, "name", None),
        "view_transform": bpy.context.scene.view_settings.view_transform,
        "solid": {"workbench": [bpy.context.scene.display.shading.light, bpy.context.scene.display.shading.color_type],
                  "screens": {screen.name: [[space.shading.light, space.shading.color_type] for area in screen.areas
                                            for space in area.spaces if space.type == "VIEW_3D"]
                              for screen in bpy.data.screens},
                  "current_screen": bpy.context.screen.name},
        "materials": {m.name: util.material_state(m) for m in bpy.data.materials if m.library is None},
        "objects": {obj.name: {"bake_attributes": sorted(a.name for a in obj.data.attributes
                                                         if a.name.startswith("radiosity")),
                               "modifiers": [m.name for m in obj.modifiers],
                               "slots": [s.material.name if s.material else None for s in obj.material_slots]}
                    for obj in bpy.context.scene.objects if obj.type == "MESH"},
        "node_groups": sorted(group.name for group in bpy.data.node_groups),
        "material_names": sorted(m.name for m in bpy.data.materials),
    }


addon = util.load_addon()
states = []
for action in util.arguments():
    warnings = []
    if action == "rebake":
        warnings = addon.bake_job.run_bake(bpy.context, tolerance=0.05, samples=8).warnings
    elif action == "remove-all":
        assert bpy.ops.radiosity.remove_bake(selected_only=False) == {'FINISHED'}
    elif action.startswith("remove:"):
        for obj in bpy.context.scene.objects:
            obj.select_set(obj.name == action[len("remove:"):])
        assert bpy.ops.radiosity.remove_bake(selected_only=True) == {'FINISHED'}
    elif action != "state":
        raise SystemExit("unknown action %r" % action)
    states.append(state(warnings))
util.emit(states)
