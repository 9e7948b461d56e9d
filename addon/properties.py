"""Bake settings stored on the scene as scene.animrad."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import native, writeback
from .display_names import LAST_FRAME, LIGHT_GROUP_NAME, LIGHT_SWITCH_NODE

def _follow_scene_range(settings, context):
    """Unticking "Use Scene Range" starts the custom range at the scene's, not at an arbitrary one."""
    if not settings.use_scene_range:
        settings.frame_start, settings.frame_end = context.scene.frame_start, context.scene.frame_end


def _get_error_target(settings):
    return 100.0 * settings.tolerance


def _set_error_target(settings, percent):
    settings.tolerance = percent / 100.0


# The switch lives in the file's shared light group, not in these settings.
def _get_baked_light(_settings) -> bool:
    switch = writeback.light_switch()
    return switch is None or switch.default_value > 0.5


def _set_baked_light(_settings, value: bool) -> None:
    switch = writeback.light_switch()
    if switch is not None:
        switch.default_value = 1.0 if value else 0.0


class RadiositySceneSettings(bpy.types.PropertyGroup):
    use_scene_range: BoolProperty(
        name="Use Scene Range", default=True, update=_follow_scene_range,
        description="Bake the scene's frame range; untick to bake a part of it (frames outside it keep "
                    "showing the nearest baked frame)")
    frame_start: IntProperty(name="Frame Start", default=1, min=0, max=LAST_FRAME, description="First frame to bake")
    frame_end: IntProperty(name="End", default=250, min=0, max=LAST_FRAME, description="Last frame to bake")
    tolerance: FloatProperty(
        name="Tolerance", default=0.02, min=0.0, max=1.0, precision=4,
        description="The error target as a fraction (0.02 is 2 %)")
    error_target: FloatProperty(
        name="Error Target", subtype='PERCENTAGE', min=0.0, max=100.0, soft_min=0.1, soft_max=10.0,
        precision=2, step=10, get=_get_error_target, set=_set_error_target,
        description="Stop when, in every frame, the light left unshot is at most this share of the scene's "
                    "and would add at most this share to each object's own light; with the ambient term "
                    "on, about the error left on every object, a room lit through its window included. "
                    "Lower is more accurate and takes longer (presets: Draft 5 %, Medium 2 %, Final 0.5 %)")
    max_shots: IntProperty(
        name="Max Shots", default=0, min=0,
        description="Stop after this many shots even when the error target is not reached (per frame in "
                    "Per Frame mode), to bound the time a bake takes; 0 means no limit")
    samples: IntProperty(
        name="Visibility Rays", default=16, min=1,
        description="Rays from each receiver towards each surface or light that shoots light at it: more "
                    "give smoother shadow edges, and the bake's time grows with them")
    mode: EnumProperty(
        name="Mode", default='SIMULTANEOUS',
        items=[('SIMULTANEOUS', "All Frames at Once",
                "One shooter order for all frames: no flicker, and static light paths are traced once"),
               ('PER_FRAME', "Frame by Frame",
                "Each frame solved on its own: flickers when stopped early; for comparisons")])
    ambient: BoolProperty(
        name="Ambient Term", default=True,
        description="Add an even estimate of the light not yet shot, so a bake stopped at its error target "
                    "is not too dark; costs nothing")
    compact_storage: BoolProperty(
        name="Compact Storage", default=True,
        description="Store the light of all frames in a few images per object with a weight per frame, and "
                    "per frame only what they cannot hold, within the Storage Error: far smaller files and "
                    "faster playback for long animations. Off, every frame's light is stored as it is, one "
                    "attribute a frame (radiosity_NNNN), for scripts that read it")
    storage_error: FloatProperty(
        name="Storage Error", subtype='PERCENTAGE', default=0.2, min=0.01, max=10.0, soft_max=2.0, precision=2,
        step=10, description="In every frame, the largest RMS error of the stored light over an object's "
                             "corners, as a share of the object's light level")
    setup_viewing: BoolProperty(
        name="Show in Solid Mode", default=True,
        description="After baking, the 3D viewports of this screen and Workbench renders show the baked "
                    "light in Solid mode (flat lighting, attribute color); the materials show it in Material "
                    "Preview, Rendered mode and renders either way")
    material_override: BoolProperty(
        name="Material Override", default=False,
        description="After baking, the view layer renders every object with the baked light alone (emission "
                    "of the radiosity attribute) instead of its materials")
    baked_light: BoolProperty(
        name="Baked Light", get=_get_baked_light, set=_set_baked_light,
        description="Materials show the baked light on baked objects; off, they render as they were. The "
                    "switch is the Value node \"%s\" in the node group \"%s\" (1 or 0), so it works "
                    "without the add-on" % (LIGHT_SWITCH_NODE, LIGHT_GROUP_NAME))


# Settings whose maximum is the library's (native.limits() key).
_LIBRARY_MAXIMA = {"samples": "max_samples"}


def _apply_library_maxima():
    """Gives the settings the library's maxima; without a loadable library they stay unbounded and
    the bake reports why the library cannot be loaded."""
    try:
        limits = native.limits()
    except native.RadiosityError:
        limits = {}
    annotations = RadiositySceneSettings.__annotations__
    for name, key in _LIBRARY_MAXIMA.items():
        keywords = dict(annotations[name].keywords)
        keywords.pop("max", None)
        if key in limits:
            keywords["max"] = limits[key]
        annotations[name] = IntProperty(**keywords)


def register():
    _apply_library_maxima()  # before the class is registered: Blender reads the annotations then
    bpy.utils.register_class(RadiositySceneSettings)
    bpy.types.Scene.animrad = bpy.props.PointerProperty(type=RadiositySceneSettings)


def unregister():
    del bpy.types.Scene.animrad
    bpy.utils.unregister_class(RadiositySceneSettings)
