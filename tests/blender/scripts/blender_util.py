"""Helpers shared by the inspection scripts that the tests run inside Blender."""

import json
import math
import sys
from array import array

RADIOSITY_PREFIX = "radiosity_"
ADDON_PACKAGE = "animated_radiosity"


def load_addon(before_register=None):
    """Registers addon/ from the repository exactly as bake.py does (bake.py imported, not run)."""
    import importlib.util
    import os
    repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    spec = importlib.util.spec_from_file_location("bake", os.path.join(repository, "bake.py"))
    bake = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bake)
    return bake.load_addon(before_register)


def arguments():
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def addon_loaded():
    """Whether the add-on is enabled or imported in this Blender (it must not be, to prove that a
    baked file plays back on its own)."""
    import bpy
    return ADDON_PACKAGE in bpy.context.preferences.addons or ADDON_PACKAGE in sys.modules


def emit(result):
    """The one line the test parses (blender_run.run_script)."""
    print("RESULT " + json.dumps(result), flush=True)


def rgb_values(attribute):
    """The RGB triples of a color attribute, flattened (alpha dropped)."""
    rgba = array("f", bytes(4 * 4 * len(attribute.data)))
    attribute.data.foreach_get("color", rgba)
    return [value for index, value in enumerate(rgba) if index % 4 != 3]


def summary(values):
    """Finiteness and per-channel min / max / mean of flattened RGB values."""
    channels = [values[c::3] for c in range(3)]
    count = len(channels[0])
    return {
        "count": count,
        "finite": all(math.isfinite(v) for v in values),
        "min": [min(ch) if count else None for ch in channels],
        "max": [max(ch) if count else None for ch in channels],
        "mean": [math.fsum(ch) / count if count else None for ch in channels],
    }


def radiosity_attributes(mesh):
    return sorted(a.name for a in mesh.attributes if a.name.startswith(RADIOSITY_PREFIX))
