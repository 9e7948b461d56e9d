"""Add-on preferences: what belongs to the machine, not to the .blend (the library, the threads)."""
import bpy
from bpy.props import IntProperty, StringProperty

from . import native


def _apply_library_path(preferences, _context):
    native.set_library_path(bpy.path.abspath(preferences.library_path) if preferences.library_path else None)


class RadiosityPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    library_path: StringProperty(
        name="Library", subtype='FILE_PATH', update=_apply_library_path,
        description="A radiosity library (libanimrad.so) to use instead of the add-on's own, e.g. a build of "
                    "your own; takes effect when Blender restarts. Empty: the add-on's")
    threads: IntProperty(
        name="Threads", default=0, min=0,
        description="Worker threads for bakes on this machine; 0 uses all cores. Results are the same "
                    "for any number")

    def draw(self, _context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "library_path")
        layout.prop(self, "threads")


def current():
    """These preferences, or None when the add-on runs without being enabled (bake.py's own copy)."""
    addon = bpy.context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


def register():
    bpy.utils.register_class(RadiosityPreferences)
    preferences = current()
    if preferences is not None:
        _apply_library_path(preferences, None)


def unregister():
    bpy.utils.unregister_class(RadiosityPreferences)
