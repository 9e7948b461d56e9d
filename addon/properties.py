"""Bake settings stored on the scene as scene.animrad."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import native, writeback
from .display_names import LAST_FRAME, LIGHT_GROUP_NAME, LIGHT_SWITCH_NODE

# preset -> (tolerance, samples per shooter). The tolerance is the light left unshot (the library's
# residual), so each preset names its error target; the samples stay the library's default, as
# their noise does not shrink with the tolerance.
QUALITY_PRESETS = {
    'DRAFT': (0.05, 16),
    'MEDIUM': (0.02, 16),
    'FINAL': (0.005, 16),
}


def _apply_quality(settings, _context):
    settings.tolerance, settings.samples = QUALITY_PRESETS[settings.quality]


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
        name="Scene Frame Range", default=True,
        description="Bake the scene's frame range instead of the range below")
    frame_start: IntProperty(name="Start", default=1, min=0, max=LAST_FRAME, description="First frame to bake")
    frame_end: IntProperty(name="End", default=250, min=0, max=LAST_FRAME,
                           description="Last frame to bake")
    quality: EnumProperty(
        name="Quality", default='MEDIUM', update=_apply_quality,
        description="How much of the light may be left unshot when the bake stops "
                    "(sets the tolerance and the samples per shooter)",
        items=[('DRAFT', "Draft (5 %)", "Stop with 5 % of the light left unshot, for previews"),
               ('MEDIUM', "Medium (2 %)", "Stop with 2 % of the light left unshot"),
               ('FINAL', "Final (0.5 %)", "Stop with 0.5 % of the light left unshot, for the final render")])
    tolerance: FloatProperty(
        name="Tolerance", default=QUALITY_PRESETS['MEDIUM'][0], min=0.0, max=1.0, precision=4, step=0.01,
        description="Stop when, in every frame, the unshot power is at most this fraction of the initial power "
                    "(for each part of the scene that is lit on its own, of that part's power)")
    max_shots: IntProperty(
        name="Max Shots", default=0, min=0,
        description="Stop after this many shots (per frame in per-frame mode); 0 means no limit")
    samples: IntProperty(
        name="Samples", default=QUALITY_PRESETS['MEDIUM'][1], min=1,
        description="Visibility rays per receiver and shooter")
    mode: EnumProperty(
        name="Mode", default='SIMULTANEOUS',
        items=[('SIMULTANEOUS', "Simultaneous", "One shooter order for all frames: no flicker"),
               ('PER_FRAME', "Per Frame", "Each frame solved on its own (comparison baseline)")])
    threads: IntProperty(name="Threads", default=0, min=0, description="Worker threads; 0 uses all cores")
    ambient: BoolProperty(
        name="Ambient Term", default=True,
        description="Add an even estimate of the light not yet shot to the results, so a bake stopped "
                    "early is not too dark")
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
_LIBRARY_MAXIMA = {"samples": "max_samples", "threads": "max_threads"}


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
