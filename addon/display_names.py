"""The names a bake leaves in the .blend (pure data, no bpy): the write-back creates them and the
exporter must recognise them, so both read them here."""
import re

DISPLAY_ATTRIBUTE = "radiosity"            # the current frame's values: active and render color attribute
BACK_DISPLAY_ATTRIBUTE = "radiosity_back"  # the same for the back of an open surface
# The incoming light (irradiance / pi) of an image-textured mesh, front and back: the materials
# multiply it by the texture per pixel.
LIGHT_ATTRIBUTE = "radiosity_light"
BACK_LIGHT_ATTRIBUTE = "radiosity_light_back"
DISPLAY_LAYERS = (DISPLAY_ATTRIBUTE, BACK_DISPLAY_ATTRIBUTE, LIGHT_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE)
DISPLAY_MODIFIER_NAME = "Radiosity Display"  # ours; it never changes geometry
DISPLAY_GROUP_NAME = "Radiosity Display"     # the modifier's node group
DISPLAY_MATERIAL_NAME = "Radiosity Emission"  # the view layer's material override (an option)
# Set to 1 on the points by the display modifier, so only a baked object's evaluated mesh has it: a
# missing float attribute reads 0 in Cycles and Eevee (a missing color's Alpha reads 1 in both).
BAKED_FLAG_ATTRIBUTE = "radiosity_baked"
TEXTURED_FLAG_ATTRIBUTE = "radiosity_textured"  # the same, 1 where the bake holds the incoming light
LIGHT_GROUP_NAME = "Radiosity Light"          # the shader group inserted before each Material Output
LIGHT_GROUP_MARKER = "animrad_light_version"  # identifies it (and its nodes in materials)
LIGHT_SWITCH_NODE = "Baked Light"             # the group's Value node: 1 baked light, 0 the material as it was
BAKED_MATERIAL_NAME = "Radiosity Surface"     # made for baked objects without a material
CARRIER_SUFFIX = " Radiosity"                 # the carrier of an object's bake (carriers.py): "Name Radiosity"
CARRIER_MARKER = "animrad_carrier_of"         # on a carrier: the name of the object it was made for

FRAME_DIGITS = 4  # names stay fixed-width, so the display's node group can build them from the frame
LAST_FRAME = 10 ** FRAME_DIGITS - 1


def frame_prefix(layer: str) -> str:
    """What a display layer's per-frame attributes start with; the frame's digits follow."""
    return layer + "_"


def frame_attribute(layer: str, frame: int) -> str:
    """The per-frame attribute of a display layer: radiosity_NNNN, radiosity_back_NNNN, ..."""
    return "%s%0*d" % (frame_prefix(layer), FRAME_DIGITS, frame)


_BAKED_NAME = re.compile("(%s)\\d{%d}" % ("|".join(re.escape(frame_prefix(name)) for name in DISPLAY_LAYERS),
                                          FRAME_DIGITS))


def is_bake_attribute(name: str) -> bool:
    return name in DISPLAY_LAYERS or _BAKED_NAME.fullmatch(name) is not None
