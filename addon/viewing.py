"""Showing a bake beyond the materials (touches bpy): Solid shading by attribute color in the current
screen's 3D viewports and in Workbench renders, and optionally the view layer's material override.

Each switched shading's own (light, color) is kept on its scene or screen, so Remove Bake can give
it back in any later session. Viewport shading is interface data, which undo does not restore: undo
and redo handlers give the switched viewports their own shading whenever the file stops holding a
bake, and the bake's when it holds one again.
"""
import bpy
from bpy.app.handlers import persistent

from . import writeback
from .display_names import DISPLAY_MATERIAL_NAME

_SHOWN = ('FLAT', 'VERTEX')
_RECORD = "animrad_solid_before"  # on a scene or screen: {shading key: "LIGHT COLOR_TYPE"} before the bake
_showing = False  # whether the file held a bake when last looked at


def _shadings(owner):
    """(key, shading): a scene's Workbench render shading, or the 3D viewports of a screen."""
    if isinstance(owner, bpy.types.Scene):
        yield "workbench", owner.display.shading
        return
    for area_index, area in enumerate(owner.areas):
        for space_index, space in enumerate(area.spaces):
            if space.type == 'VIEW_3D':
                yield "%d/%d" % (area_index, space_index), space.shading


def show_in_solid(scene, screen) -> None:
    """Solid mode shows the bake, flat: in Workbench renders and the screen's 3D viewports (no other)."""
    global _showing
    for owner in (scene, screen):
        if owner is None:  # no screen: a script's context
            continue
        if _RECORD not in owner:
            owner[_RECORD] = {}
        record = owner[_RECORD]
        for key, shading in _shadings(owner):
            if key not in record:  # the shading before the first bake shown there
                record[key] = "%s %s" % (shading.light, shading.color_type)
            shading.light, shading.color_type = _SHOWN
    _showing = True


def _apply(showing: bool) -> None:
    for owner in list(bpy.data.scenes) + list(bpy.data.screens):
        record = owner.get(_RECORD)
        if record is None:
            continue
        for key, shading in _shadings(owner):
            if key in record:
                shading.light, shading.color_type = _SHOWN if showing else record[key].split()


@persistent
def _sync(*_arguments) -> None:
    """After an undo or redo: switched shadings show the bake while the file holds one and their own
    shading otherwise. The records stay, for the next redo."""
    global _showing
    showing = writeback.file_has_bake()
    if showing != _showing:
        _showing = showing
        _apply(showing)


def restore_solid() -> None:
    """After Remove Bake has left no bake: the switched shadings get their own back."""
    global _showing
    _showing = False
    _apply(False)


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
def _on_load(*_arguments) -> None:
    global _showing
    _showing = writeback.file_has_bake()


_HANDLERS = ((bpy.app.handlers.undo_post, _sync), (bpy.app.handlers.redo_post, _sync),
             (bpy.app.handlers.load_post, _on_load))


def register():
    for handlers, handler in _HANDLERS:
        handlers.append(handler)


def unregister():
    for handlers, handler in _HANDLERS:
        if handler in handlers:
            handlers.remove(handler)
