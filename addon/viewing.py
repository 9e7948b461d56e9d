"""Showing a bake beyond the materials (touches bpy): Solid shading by attribute color in the current
screen's 3D viewports and in Workbench renders, and optionally the view layer's material override.

Viewport shading is interface data, which undo does not restore; so the viewports switched here
are remembered, and undo/redo handlers give them back their shading whenever the file stops (or
starts again) holding a bake.
"""
import bpy
from bpy.app.handlers import persistent

from . import writeback
from .display_names import DISPLAY_MATERIAL_NAME

# space pointer -> (light, color_type) the viewport had before it showed the bake
_previous_shading = {}
_showing = False  # whether the switched viewports show the bake (the file held one when last looked at)


def _view3d_spaces(screens):
    for screen in screens:
        for area in screen.areas:
            for space in area.spaces:
                if space.type == 'VIEW_3D':
                    yield space


def show_in_solid(scene, screen) -> None:
    """Solid mode shows the bake, flat: in Workbench renders and the screen's 3D viewports (no other)."""
    global _showing
    scene.display.shading.light = 'FLAT'
    scene.display.shading.color_type = 'VERTEX'
    for space in _view3d_spaces([screen] if screen is not None else []):
        _previous_shading.setdefault(space.as_pointer(), (space.shading.light, space.shading.color_type))
        space.shading.light, space.shading.color_type = 'FLAT', 'VERTEX'
    _showing = True


def use_material_override(view_layer) -> None:
    view_layer.material_override = writeback.display_material()


def remove_material_override(view_layers) -> None:
    """Takes the bake's override off the view layers and deletes it when nothing else uses it."""
    material = bpy.data.materials.get(DISPLAY_MATERIAL_NAME)
    if material is None:
        return
    for view_layer in view_layers:
        if view_layer.material_override == material:
            view_layer.material_override = None
    if material.users == 0:
        bpy.data.materials.remove(material)


@persistent
def sync_viewports(*_arguments) -> None:
    """Gives the switched viewports their own shading back when the file no longer holds a bake
    (undo of the bake, Remove Bake) and the bake's when it does again (redo)."""
    global _showing
    showing = any(writeback.is_baked(obj) for obj in bpy.data.objects)
    if showing == _showing:
        return
    _showing = showing
    for space in _view3d_spaces(bpy.data.screens):
        previous = _previous_shading.get(space.as_pointer())
        if previous is not None:
            space.shading.light, space.shading.color_type = ('FLAT', 'VERTEX') if showing else previous


@persistent
def _forget(*_arguments) -> None:
    global _showing
    _previous_shading.clear()
    _showing = False


_HANDLERS = ((bpy.app.handlers.undo_post, sync_viewports), (bpy.app.handlers.redo_post, sync_viewports),
             (bpy.app.handlers.load_post, _forget))


def register():
    for handlers, handler in _HANDLERS:
        handlers.append(handler)


def unregister():
    for handlers, handler in _HANDLERS:
        if handler in handlers:
            handlers.remove(handler)
