"""Bakes of objects whose modifiers give them other corners than their mesh has, or whose mesh other
objects share (linked duplicates, each with its own light) (touches bpy).

A Subdivision Surface, Mirror, Array, Bevel or Solidify modifier gives the object more corners than
its mesh data, and an attribute of the mesh holds one value per corner of the mesh. The results,
one per evaluated corner, go into a carrier instead: a mesh of the evaluated surface (object space,
as in the first baked frame) holding the per-frame attributes, and an object for it that is in no
collection, so it neither renders nor shows, and that the display modifier's Carrier input keeps.
The modifiers stay as the user made them. The display reads the carrier by corner index where the
object evaluates to the carrier's corners (in every render, and in viewports at the render levels),
and from the nearest point of the carrier's surface where it does not (a viewport at fewer
subdivision levels: a preview, exact where the object does not deform).
"""
from typing import Dict, Optional

import bpy
import numpy as np

from .display_names import CARRIER_MARKER, CARRIER_SUFFIX
from .scene_data import BakeError, EvaluatedSurface


def new_carrier(obj, surface: EvaluatedSurface, attributes: Dict[str, np.ndarray]):
    """A carrier of the surface for obj with attributes {name: (C, 4) RGBA per corner}."""
    starts = np.concatenate(([0], np.cumsum(surface.face_sizes)[:-1])).astype(np.int64)
    faces = [surface.corner_vertices[start:start + size].tolist()
             for start, size in zip(starts.tolist(), surface.face_sizes.tolist())]
    mesh = bpy.data.meshes.new(obj.name + CARRIER_SUFFIX)
    try:
        mesh.from_pydata(surface.positions.tolist(), [], faces)
        if len(mesh.loops) != len(surface.corner_vertices):
            raise BakeError("object '%s': cannot store its bake (%d evaluated corners, %d stored)"
                            % (obj.name, len(surface.corner_vertices), len(mesh.loops)))
        for name, values in attributes.items():
            mesh.attributes.new(name, 'FLOAT_COLOR', 'CORNER').data.foreach_set("color", values.ravel())
        carrier = bpy.data.objects.new(mesh.name, mesh)
    except BaseException:
        bpy.data.meshes.remove(mesh)
        raise
    carrier[CARRIER_MARKER] = obj.name
    carrier.hide_render = True  # in no collection it never renders; this says so where it is listed
    return carrier


def take_name(carrier) -> None:
    """Gives a carrier (and its mesh) its object's carrier name, which a replaced carrier held while
    the new one was made."""
    name = carrier[CARRIER_MARKER] + CARRIER_SUFFIX
    carrier.name = carrier.data.name = name


def carrier_in(modifier) -> Optional[bpy.types.Object]:
    """The carrier a display modifier holds (in its Carrier input, whatever the group's version), if any."""
    return next((value for value in modifier.values()
                 if isinstance(value, bpy.types.Object) and value.get(CARRIER_MARKER) is not None), None)


def remove(carrier) -> None:
    """Removes a carrier and, when nothing else uses it, its mesh."""
    mesh = carrier.data
    bpy.data.objects.remove(carrier)
    if mesh.users == 0:
        bpy.data.meshes.remove(mesh)
