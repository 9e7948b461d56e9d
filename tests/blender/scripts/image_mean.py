"""Prints the mean RGB of each image file given. Arguments: IMAGE [IMAGE ...]."""

import math
import os
import sys
from array import array

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

means = {}
for path in util.arguments():
    image = bpy.data.images.load(path)
    pixels = array("f", bytes(4 * len(image.pixels)))
    image.pixels.foreach_get(pixels)
    means[os.path.basename(path)] = [math.fsum(pixels[c::4]) / (len(pixels) // 4) for c in range(3)]
util.emit(means)
