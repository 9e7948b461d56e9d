"""The add-on's place in Blender's interface: a "Radiosity" tab in the 3D viewport's sidebar (N), where
the bake is watched (progress, Stop and Cancel beside the view being orbited), and an entry in the
Render menu, which F3 search lists. Render Properties cannot hold it above the engines' own panels:
add-on panels come after every built-in one there."""
import os
import textwrap

import bpy
from bl_operators.presets import AddPresetBase
from bl_ui.utils import PresetPanel

from . import operators, writeback

PRESET_SUBDIR = "animated_radiosity/bake"
_SHIPPED_PRESETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "presets")


class RADIOSITY_PT_presets(PresetPanel, bpy.types.Panel):
    bl_label = "Bake Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"
    preset_add_operator = "radiosity.preset_add"

    def draw(self, _context):
        """Blender's preset list, with the presets shipped in the add-on first (Draft, Medium, Final)."""
        layout = self.layout
        layout.emboss = 'PULLDOWN_MENU'
        layout.operator_context = 'EXEC_DEFAULT'
        self.path_menu([_SHIPPED_PRESETS] + bpy.utils.preset_paths(PRESET_SUBDIR), self.preset_operator,
                       filter_ext=lambda extension: extension.lower() == ".py",
                       add_operator=self.preset_add_operator,
                       display_name=lambda name: bpy.path.display_name(name, title_case=False))


class RADIOSITY_OT_preset_add(AddPresetBase, bpy.types.Operator):
    """Save the bake settings as a preset, or remove one you saved"""
    bl_idname = "radiosity.preset_add"
    bl_label = "Add Bake Preset"
    preset_menu = "RADIOSITY_PT_presets"
    # Full paths, no preset_defines: under Python 3.13 (Blender 4.3 on Debian 13) names that
    # AddPresetBase exec()s are not seen by its eval() of the values.
    preset_values = ["bpy.context.scene.animrad." + name for name in ("tolerance", "max_shots", "samples", "mode",
                                                                      "ambient")]
    preset_subdir = PRESET_SUBDIR


class RadiositySidebarPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Radiosity"

    @classmethod
    def poll(cls, context):
        return context.scene is not None


def _draw_running(layout, bake) -> None:
    column = layout.column(align=True)
    for line in bake.status_lines():  # one fact per line: the sidebar is narrow
        column.label(text=line)
    row = layout.row(align=True)
    stop = row.row(align=True)
    stop.enabled = bake.solving  # while the frames are read there is nothing to keep yet
    stop.operator("radiosity.bake_control", text="Stop", icon='PAUSE').action = 'STOP'
    row.operator("radiosity.bake_control", text="Cancel", icon='CANCEL').action = 'CANCEL'


class RADIOSITY_PT_bake(RadiositySidebarPanel, bpy.types.Panel):
    bl_label = "Animated Radiosity"

    def draw_header_preset(self, _context):
        RADIOSITY_PT_presets.draw_panel_header(self.layout)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        bake = operators.running_bake()
        if bake is not None:
            _draw_running(layout, bake)
        else:
            layout.operator("radiosity.bake", text="Bake", icon='RENDER_ANIMATION')
        layout.prop(settings, "error_target")
        column = layout.column(align=True)
        # The range shown is the one that is baked: the scene's own (editing it edits the scene's) or the custom one.
        frames = context.scene if settings.use_scene_range else settings
        column.prop(frames, "frame_start", text="Frame Start")
        column.prop(frames, "frame_end", text="End")
        toggles = layout.column()
        toggles.use_property_split = False  # full width: a narrow sidebar cuts split labels
        toggles.prop(settings, "use_scene_range")
        toggles.prop(settings, "setup_viewing")


class RADIOSITY_PT_bake_result(RadiositySidebarPanel, bpy.types.Panel):
    bl_label = "Baked Light"
    bl_parent_id = "RADIOSITY_PT_bake"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        toggles = layout.column()
        toggles.use_property_split = False  # full width: a narrow sidebar cuts split labels
        toggles.prop(settings, "material_override")
        toggles.prop(settings, "compact_storage")
        row = layout.row()
        row.enabled = settings.compact_storage
        row.prop(settings, "storage_error")
        row = toggles.row()
        row.enabled = writeback.light_switch() is not None
        row.prop(settings, "baked_light", text="Materials Show Bake")
        column = layout.column(align=True)  # one button per row: the sidebar is narrow
        column.operator("radiosity.remove_bake", text="Remove from Selected").selected_only = True
        column.operator("radiosity.remove_bake", text="Remove All").selected_only = False


class RADIOSITY_PT_bake_advanced(RadiositySidebarPanel, bpy.types.Panel):
    bl_label = "Advanced"
    bl_parent_id = "RADIOSITY_PT_bake"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        layout.prop(settings, "max_shots")
        layout.prop(settings, "samples")
        layout.prop(settings, "mode")
        layout.prop(settings, "ambient")


class RADIOSITY_PT_last_bake(RadiositySidebarPanel, bpy.types.Panel):
    bl_label = "Last Bake"
    bl_parent_id = "RADIOSITY_PT_bake"

    @classmethod
    def poll(cls, _context):
        return operators.last_outcome() is not None

    def draw(self, context):
        icon, message, warnings = operators.last_outcome()
        # Labels do not wrap: wrap to the sidebar's width (at most 8 pixels a character at scale 1,
        # less the icon's column).
        width = max(20, int(context.region.width / (8 * context.preferences.view.ui_scale)) - 4)
        column = self.layout.column(align=True)
        for text, first_icon in [(message, icon)] + [(warning, 'ERROR') for warning in warnings]:
            # A message listing several problems has one line each: each starts a paragraph.
            lines = [line for paragraph in text.splitlines() for line in textwrap.wrap(paragraph, width)]
            for index, line in enumerate(lines):
                column.label(text=line, icon=first_icon if index == 0 else 'BLANK1')


def draw_render_menu(menu, _context) -> None:
    menu.layout.separator()
    menu.layout.operator("radiosity.bake", icon='RENDER_ANIMATION')


classes = (RADIOSITY_PT_presets, RADIOSITY_OT_preset_add, RADIOSITY_PT_bake, RADIOSITY_PT_bake_result,
           RADIOSITY_PT_bake_advanced, RADIOSITY_PT_last_bake)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_render.append(draw_render_menu)


def unregister():
    bpy.types.TOPBAR_MT_render.remove(draw_render_menu)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
