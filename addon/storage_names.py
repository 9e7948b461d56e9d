"""The names compact storage (compact_storage.py) leaves in the .blend (pure data, no bpy), beside
display_names.py's: each corner's element, on the mesh (or its carrier); the elements' images and
slots in a carrier "Name Radiosity Elements", one point an element; the per-frame weights and kept
values in a carrier "Name Radiosity Frames", a run of points a frame."""

ELEMENT_ATTRIBUTE = "radiosity_element"
ELEMENTS_SUFFIX = " Radiosity Elements"
FRAMES_SUFFIX = " Radiosity Frames"
CARRIER_SUFFIX_MARKER = "animrad_carrier_suffix"  # on a carrier: what follows its object's name in its own


def image_attribute(layer: str, image: int) -> str:
    """A display layer's image of compact storage, on the elements' carrier: radiosity_image_0, ..."""
    return "%s_image_%d" % (layer, image)


def slot_attribute(layer: str) -> str:
    """Each element's point in a frame's run of the frames' carrier where it is kept, or -1."""
    return layer + "_slot"


def frames_attribute(layer: str) -> str:
    """A display layer's weights and kept values of every frame, on the frames' carrier."""
    return layer + "_frames"
