"""Animated Radiosity: flicker-free diffuse global illumination baked for every frame."""

bl_info = {
    "name": "Animated Radiosity",
    "author": "Animated Radiosity developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > Radiosity; Render > Bake Animated Radiosity",
    "description": "Bakes diffuse radiosity for every frame of an animation into color attributes",
    "category": "Render",
}

import bpy

from . import operators, preferences, properties, ui, viewing


def register():
    preferences.register()  # first: the library it names is the one the settings' limits come from
    properties.register()
    for cls in operators.classes:
        bpy.utils.register_class(cls)
    ui.register()
    viewing.register()


def unregister():
    viewing.unregister()
    ui.unregister()
    for cls in reversed(operators.classes):
        bpy.utils.unregister_class(cls)
    properties.unregister()
    preferences.unregister()
