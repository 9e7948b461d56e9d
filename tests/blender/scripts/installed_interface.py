"""Installs the add-on zip the way a user does and reports what its interface offers: where the
panel is, the Render menu entry, the presets (shipped and saved), the preferences, the custom frame
range and the error target. Arguments: PACKAGE.zip. Run with the user folders pointed at an empty
temporary folder (blender_run.isolated_user_folders)."""

import os
import sys

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

(package,) = util.arguments()
bpy.ops.preferences.addon_install(filepath=package)
addon_utils.enable(util.ADDON_PACKAGE, default_set=True)
module = sys.modules[util.ADDON_PACKAGE]
scene = bpy.context.scene
settings = scene.animrad
result = {}

panel = bpy.types.RADIOSITY_PT_bake
result["panel"] = [panel.bl_space_type, panel.bl_region_type, panel.bl_category]
result["render_menu"] = module.ui.draw_render_menu in getattr(bpy.types.TOPBAR_MT_render.draw, "_draw_funcs", [])

shipped = os.path.join(os.path.dirname(module.__file__), "presets")
result["shipped_presets"] = sorted(os.listdir(shipped))
bpy.ops.script.execute_preset(filepath=os.path.join(shipped, "Final.py"), menu_idname="RADIOSITY_PT_presets")
result["final"] = {"tolerance": settings.tolerance, "error_target": settings.error_target,
                   "menu_label": bpy.types.RADIOSITY_PT_presets.bl_label}

settings.tolerance, settings.samples = 0.003, 24
bpy.ops.radiosity.preset_add(name="Night Shots")
saved = os.path.join(bpy.utils.user_resource('SCRIPTS'), "presets", module.ui.PRESET_SUBDIR, "Night_Shots.py")
result["saved_preset_exists"] = os.path.isfile(saved)
settings.tolerance, settings.samples = 0.05, 16
bpy.ops.script.execute_preset(filepath=saved, menu_idname="RADIOSITY_PT_presets")
result["saved"] = {"tolerance": settings.tolerance, "samples": settings.samples}

preferences = bpy.context.preferences.addons[util.ADDON_PACKAGE].preferences
result["default_threads"] = module.bake_job.settings_from_scene(scene).threads
preferences.threads = 1
result["preferred_threads"] = module.bake_job.settings_from_scene(scene).threads

scene.frame_start, scene.frame_end = 5, 17
settings.use_scene_range = False
result["custom_range"] = [settings.frame_start, settings.frame_end]
custom = module.bake_job.settings_from_scene(scene)
result["custom_settings_range"] = [custom.frame_start, custom.frame_end]
util.emit(result)
