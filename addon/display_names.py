"""The names a bake leaves in the .blend (pure data, no bpy): the write-back creates them and the
exporter must recognise them, so both read them here."""
import re

DISPLAY_ATTRIBUTE = "radiosity"            # the current frame's values: active and render color attribute
BACK_DISPLAY_ATTRIBUTE = "radiosity_back"  # the same for the back of an open surface
DISPLAY_MODIFIER_NAME = "Radiosity Display"  # ours; it never changes geometry
DISPLAY_GROUP_NAME = "Radiosity Display"     # the modifier's node group
DISPLAY_MATERIAL_NAME = "Radiosity Emission"  # the view layer's material override

ATTRIBUTE_PREFIX = DISPLAY_ATTRIBUTE + "_"
BACK_ATTRIBUTE_PREFIX = BACK_DISPLAY_ATTRIBUTE + "_"
FRAME_DIGITS = 4  # names stay fixed-width, so the display's node group can build them from the frame
LAST_FRAME = 10 ** FRAME_DIGITS - 1
_BAKED_NAME = re.compile("(%s|%s)\\d{%d}" % (re.escape(ATTRIBUTE_PREFIX), re.escape(BACK_ATTRIBUTE_PREFIX), FRAME_DIGITS))


def attribute_name(frame: int) -> str:
    """The per-frame attribute, radiosity_NNNN."""
    return "%s%0*d" % (ATTRIBUTE_PREFIX, FRAME_DIGITS, frame)


def back_attribute_name(frame: int) -> str:
    """The per-frame attribute of the back of an open surface, radiosity_back_NNNN."""
    return "%s%0*d" % (BACK_ATTRIBUTE_PREFIX, FRAME_DIGITS, frame)


def is_bake_attribute(name: str) -> bool:
    return name in (DISPLAY_ATTRIBUTE, BACK_DISPLAY_ATTRIBUTE) or _BAKED_NAME.fullmatch(name) is not None
