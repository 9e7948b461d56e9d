"""Blender lights to animrad (touches bpy): sampled once per frame by the exporter.

Units match Cycles (checked against Cycles renders of a diffuse plane):
  - point and spot lights of power P: radiant intensity P / (4 pi), a spot dimmed by the cosine
    to its axis in 3.x only;
  - sun of strength S: irradiance S;
  - area light of power P and world-space area A: a one-sided emitter of radiance P / (pi A)
    facing the light's -Z (Blender 4.0+; P / (4 A) in 3.x).
"""
import math
from typing import Optional

import bpy
import numpy as np

from . import geometry
from .scene_data import BakeError, LightData, MeshData, collapse_constant

_DIRECT_TYPES = ('POINT', 'SPOT', 'SUN')
# Cycles 4.0 made an area light of power P emit exactly P (radiance P / (pi A)); 3.x used P / (4 A).
# It also stopped dimming a spot by the cosine to its axis. Those are the renderer's conventions,
# with nothing in the API to detect them by but the version.
_CYCLES_4 = bpy.app.version >= (4, 0, 0)
_AREA_POWER_PER_RADIANCE = math.pi if _CYCLES_4 else 4.0
_SPOT_FALLOFF = 'NONE' if _CYCLES_4 else 'COSINE'


def _matrix(obj) -> np.ndarray:
    return np.array(obj.matrix_world, dtype=np.float64)


def casts_shadows(light) -> bool:
    """Cycles' Cast Shadow of a light (Light.use_shadow since 4.2, cycles.cast_shadow before)."""
    cycles = getattr(light, "cycles", None)
    if cycles is not None and hasattr(cycles, "cast_shadow"):
        return bool(cycles.cast_shadow)
    return bool(getattr(light, "use_shadow", True))


def _direction(matrix: np.ndarray) -> np.ndarray:
    """The light's -Z axis in world space: the way Blender's spot, sun and area lights shine."""
    axis = -matrix[:3, 2]
    return (axis / np.linalg.norm(axis)).astype(np.float32)


class LightTrack:
    """One light object's values over the frame range."""

    def __init__(self, obj):
        self.obj = obj
        self.name = obj.name
        self.type = obj.data.type
        self._positions, self._directions, self._colors, self._present = [], [], [], []
        self._outlines = []
        self._shape = None
        self.spot_angle, self.spot_blend = 0.0, 0.0
        self.casts_shadows = casts_shadows(obj.data)
        self.problem: Optional[str] = None  # why it cannot be baked; it is then read no further

    def sample(self, evaluated_obj, present: bool) -> None:
        light = evaluated_obj.data
        matrix = _matrix(evaluated_obj)
        power = np.array(light.color[:3], dtype=np.float64) * light.energy * present
        self._present.append(present)
        if self.type == 'AREA':
            self._sample_area(light, matrix, power)
            return
        self._positions.append(matrix[:3, 3].astype(np.float32))
        self._directions.append(_direction(matrix))
        intensity = power if self.type == 'SUN' else power / (4.0 * math.pi)
        self._colors.append(intensity.astype(np.float32))
        if self.type == 'SPOT':
            self.spot_angle, self.spot_blend = float(light.spot_size), float(light.spot_blend)

    def _sample_area(self, light, matrix: np.ndarray, power: np.ndarray) -> None:
        square = light.shape in ('SQUARE', 'DISK')
        outline = geometry.area_light_outline(light.shape, light.size, light.size if square else light.size_y)
        if self._shape is not None and len(outline) != len(self._outlines[0]):
            raise BakeError("area light '%s' changes shape over the frame range; keep its shape "
                            "(square/rectangle or disk/ellipse) fixed" % self.name)
        self._shape = light.shape
        world = geometry.transform_points(matrix, outline)
        if geometry.flips_winding(matrix):
            world = world[::-1].copy()
        area = geometry.polygon_area(world)
        radiance = power / (_AREA_POWER_PER_RADIANCE * area) if area > 0 else np.zeros(3)
        self._outlines.append(world)
        self._colors.append(radiance.astype(np.float32))
        self._directions.append(_direction(matrix))

    def finish(self):
        """A LightData (point, spot, sun), a MeshData (area) or None when never present."""
        present = np.array(self._present, dtype=np.uint8)
        if not present.any():
            return None
        if self.type == 'AREA':
            return self._area_mesh(present)
        position = collapse_constant(np.stack(self._positions))
        direction = collapse_constant(np.stack(self._directions))
        if position.ndim != direction.ndim:  # the API takes both as often
            position, direction = np.stack(self._positions), np.stack(self._directions)
        return LightData(name=self.name, type=self.type, position=position, direction=direction,
                         intensity=collapse_constant(np.stack(self._colors)),
                         spot_angle=self.spot_angle, spot_blend=self.spot_blend,
                         spot_falloff=_SPOT_FALLOFF if self.type == 'SPOT' else 'NONE',
                         casts_shadows=self.casts_shadows)

    def _area_mesh(self, present: np.ndarray) -> MeshData:
        vertex_count = len(self._outlines[0])
        triangles = geometry.fan_triangles(vertex_count)
        # One corner per triangle corner, all with the light's normal.
        corners = np.arange(triangles.size, dtype=np.uint32).reshape(-1, 3)
        normals = np.repeat(np.stack(self._directions)[:, None, :], triangles.size, axis=1)
        positions = collapse_constant(np.stack(self._outlines), present)
        normals = collapse_constant(normals, present) if positions.ndim == 2 else normals
        emission = collapse_constant(np.stack(self._colors)[:, None, :])
        return MeshData(name=self.name, triangle_vertices=triangles, triangle_corners=corners,
                        triangle_faces=np.zeros(len(triangles), dtype=np.uint32),
                        positions=positions, corner_normals=normals,
                        reflectance=np.zeros((1, 3), dtype=np.float32), emission=emission,
                        presence=None if present.all() else present, write_back=False,
                        casts_shadows=False,  # Blender's lights never block light
                        shadowed=self.casts_shadows)


def is_exported_light(obj) -> bool:
    """Point, spot, sun and area lights; Cycles portals only guide sampling and emit nothing."""
    if obj.type != 'LIGHT' or obj.data.type not in _DIRECT_TYPES + ('AREA',):
        return False
    cycles = getattr(obj.data, "cycles", None)
    return not (cycles is not None and getattr(cycles, "is_portal", False))
