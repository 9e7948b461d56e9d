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
from typing import Dict, List, Optional

import bpy
import numpy as np

from .display_names import CARRIER_MARKER, CARRIER_SUFFIX
from .storage_names import CARRIER_SUFFIX_MARKER
from .scene_data import BakeError, EvaluatedSurface

# The kind of each attribute a carrier holds: (Blender's data type, the property foreach_set fills).
_ATTRIBUTE_TYPES = {np.dtype(np.float32): ('FLOAT_COLOR', "color"), np.dtype(np.int32): ('INT', "value")}


def _fill(mesh, domain: str, attributes: Dict[str, np.ndarray]) -> None:
    """attributes {name: (count, 4) float32 RGBA or (count,) int32}."""
    for name, values in attributes.items():
        data_type, field = _ATTRIBUTE_TYPES[values.dtype]
        mesh.attributes.new(name, data_type, domain).data.foreach_set(field, values.ravel())


def _carrier_object(obj, mesh, suffix: str):
    carrier = bpy.data.objects.new(mesh.name, mesh)
    carrier[CARRIER_MARKER] = obj.name
    carrier[CARRIER_SUFFIX_MARKER] = suffix
    carrier.hide_render = True  # in no collection it never renders; this says so where it is listed
    return carrier


def new_carrier(obj, surface: EvaluatedSurface, attributes: Dict[str, np.ndarray]):
    """A carrier of the surface for obj with corner attributes (_fill)."""
    starts = np.concatenate(([0], np.cumsum(surface.face_sizes)[:-1])).astype(np.int64)
    faces = [surface.corner_vertices[start:start + size].tolist()
             for start, size in zip(starts.tolist(), surface.face_sizes.tolist())]
    mesh = bpy.data.meshes.new(obj.name + CARRIER_SUFFIX)
    try:
        mesh.from_pydata(surface.positions.tolist(), [], faces)
        if len(mesh.loops) != len(surface.corner_vertices):
            raise BakeError("object '%s': cannot store its bake (%d evaluated corners, %d stored)"
                            % (obj.name, len(surface.corner_vertices), len(mesh.loops)))
        _fill(mesh, 'CORNER', attributes)
        return _carrier_object(obj, mesh, CARRIER_SUFFIX)
    except BaseException:
        bpy.data.meshes.remove(mesh)
        raise


def new_points(obj, suffix: str, count: int, attributes: Dict[str, np.ndarray]):
    """A carrier of `count` points (at the origin; only their attributes matter) for obj with point
    attributes (_fill): compact storage's elements or frames."""
    mesh = bpy.data.meshes.new(obj.name + suffix)
    try:
        mesh.vertices.add(count)
        _fill(mesh, 'POINT', attributes)
        return _carrier_object(obj, mesh, suffix)
    except BaseException:
        bpy.data.meshes.remove(mesh)
        raise


def take_name(carrier) -> None:
    """Gives a carrier (and its mesh) its object's carrier name, which a replaced carrier held while
    the new one was made."""
    name = carrier[CARRIER_MARKER] + carrier.get(CARRIER_SUFFIX_MARKER, CARRIER_SUFFIX)
    carrier.name = carrier.data.name = name


def carriers_in(modifier) -> List[bpy.types.Object]:
    """The carriers a display modifier holds (in its object inputs, whatever the group's version)."""
    return [value for value in modifier.values()
            if isinstance(value, bpy.types.Object) and value.get(CARRIER_MARKER) is not None]


def carrier_in(modifier) -> Optional[bpy.types.Object]:
    """The carrier of the evaluated surface a display modifier holds, if any."""
    return next((carrier for carrier in carriers_in(modifier)
                 if carrier.get(CARRIER_SUFFIX_MARKER, CARRIER_SUFFIX) == CARRIER_SUFFIX), None)


def remove(carrier) -> None:
    """Removes a carrier and, when nothing else uses it, its mesh."""
    mesh = carrier.data
    bpy.data.objects.remove(carrier)
    if mesh.users == 0:
        bpy.data.meshes.remove(mesh)
