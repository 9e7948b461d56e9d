"""Animated Radiosity: flicker-free diffuse global illumination baked for every frame."""

bl_info = {
    "name": "Animated Radiosity",
    "author": "Animated Radiosity developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Render > Animated Radiosity",
    "description": "Bakes diffuse radiosity for every frame of an animation into color attributes",
    "category": "Render",
}

import bpy

from . import operators, properties, ui, viewing

_classes = operators.classes + ui.classes


def register():
    properties.register()  # first: it registers the settings the other classes use
    for cls in _classes:
        bpy.utils.register_class(cls)
    viewing.register()


def unregister():
    viewing.unregister()
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
    properties.unregister()
