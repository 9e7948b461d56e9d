"""Panels in Properties > Render."""
import bpy

from . import writeback


class RadiosityButtonsPanel:
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = 'render'

    @classmethod
    def poll(cls, context):
        return context.scene is not None


class RADIOSITY_PT_bake(RadiosityButtonsPanel, bpy.types.Panel):
    bl_label = "Animated Radiosity"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        layout.operator("radiosity.bake", icon='RENDER_ANIMATION')
        layout.prop(settings, "quality")
        layout.prop(settings, "use_scene_range")
        column = layout.column(align=True)
        column.active = not settings.use_scene_range
        column.prop(settings, "frame_start", text="Frame Start")
        column.prop(settings, "frame_end", text="End")
        layout.prop(settings, "setup_viewing")


class RADIOSITY_PT_bake_result(RadiosityButtonsPanel, bpy.types.Panel):
    bl_label = "Baked Light"
    bl_parent_id = "RADIOSITY_PT_bake"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        layout.prop(settings, "material_override")
        row = layout.row()
        row.enabled = writeback.light_switch() is not None
        row.prop(settings, "baked_light", text="Materials Show Bake")
        row = layout.row(align=True)
        row.operator("radiosity.remove_bake", text="Remove from Selected").selected_only = True
        row.operator("radiosity.remove_bake", text="Remove All").selected_only = False


class RADIOSITY_PT_bake_advanced(RadiosityButtonsPanel, bpy.types.Panel):
    bl_label = "Advanced"
    bl_parent_id = "RADIOSITY_PT_bake"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.animrad
        layout.prop(settings, "tolerance")
        layout.prop(settings, "max_shots")
        layout.prop(settings, "samples")
        layout.prop(settings, "mode")
        layout.prop(settings, "threads")
        layout.prop(settings, "ambient")


classes = (RADIOSITY_PT_bake, RADIOSITY_PT_bake_result, RADIOSITY_PT_bake_advanced)
