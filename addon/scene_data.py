"""Pure data handed from the Blender export to the native binding (no bpy here).

Array conventions follow animrad.h: a per-frame array has the frame as its first axis, so
positions are (V, 3) for a static mesh and (F, V, 3) for a dynamic one.
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np


class BakeError(Exception):
    """A problem the user can fix (the message names the object and the way out)."""


@dataclass
class EvaluatedSurface:
    """The faces an object's modifiers give it where their corners are not its mesh's (Subdivision
    Surface, Mirror, Array, ...), or where other objects share its mesh: the bake is stored per
    corner of these, apart from the mesh (carriers.py)."""
    positions: np.ndarray              # (V, 3) float32, object space, in the first frame read
    corner_vertices: np.ndarray        # (C,) int32
    face_sizes: np.ndarray             # (P,) int32, corners per face, in corner order


@dataclass
class MeshData:
    name: str                          # the Blender object's name (shown in library messages)
    triangle_vertices: np.ndarray      # (T, 3) uint32
    triangle_corners: np.ndarray       # (T, 3) uint32, output corners (Blender face corners)
    triangle_faces: np.ndarray         # (T,) uint32, output faces (Blender polygons)
    positions: np.ndarray              # (V, 3) or (F, V, 3) float32, world space
    corner_normals: np.ndarray         # (C, 3) or (F, C, 3) float32, world space
    reflectance: np.ndarray            # (N, 3) or (F, N, 3) float32
    emission: Optional[np.ndarray] = None   # like reflectance, or None
    presence: Optional[np.ndarray] = None   # (F,) uint8, or None for "every frame"
    write_back: bool = True            # False for area lights and non-mesh objects
    casts_shadows: bool = True         # False for area lights and objects whose shadow visibility is off
    shadowed: bool = True              # False: nothing blocks the light it shoots (an area light's Cast Shadow off)
    back_of: Optional[str] = None      # the back side of an open surface: the front's name
    evaluated_surface: Optional[EvaluatedSurface] = None  # set when the results are stored apart
    # Materials whose image texture it reads face by face (no emission): the bake also writes its
    # incoming light, which they multiply by the texture per pixel.
    textured_materials: Tuple[str, ...] = ()

    @property
    def corner_count(self) -> int:
        return self.corner_normals.shape[-2]

    @property
    def face_count(self) -> int:
        return self.reflectance.shape[-2]

    @property
    def is_dynamic(self) -> bool:
        return self.positions.ndim == 3


@dataclass
class LightData:
    name: str
    type: str                          # 'POINT', 'SPOT' or 'SUN'
    position: np.ndarray               # (3,) or (F, 3) float32
    direction: np.ndarray              # (3,) or (F, 3) float32, the way the light travels
    intensity: np.ndarray              # (3,) or (F, 3) float32; 0 in frames the light is hidden
    spot_angle: float = 0.0            # full cone angle, radians
    spot_blend: float = 0.0
    spot_falloff: str = 'NONE'         # spot: 'NONE' (flat inside the cone) or 'COSINE' (native.SPOT_FALLOFFS)
    casts_shadows: bool = True         # False: Cast Shadow off, nothing blocks its light


@dataclass
class DistantLightSet:
    """Distant lights shot at once (a world split into directions, addon/world.py)."""
    name: str
    directions: np.ndarray             # (D, 3) float32, the way each direction's light travels
    intensity: np.ndarray              # (D, 3) or (F, D, 3) float32, irradiance at normal incidence


@dataclass
class SceneData:
    frames: List[int]                  # Blender frame numbers; library frame i is frames[i]
    meshes: List[MeshData] = field(default_factory=list)
    lights: List[LightData] = field(default_factory=list)
    distant_sets: List[DistantLightSet] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)

    def warn(self, message: str) -> None:
        if message not in self.warnings:
            self.warnings.append(message)


def collapse_constant(per_frame: np.ndarray, present: Optional[np.ndarray] = None) -> np.ndarray:
    """per_frame[0] when every (present) frame holds exactly the same values, else per_frame.

    This is the exact static test: only meshes and values that really change are sent per frame.
    Frames where the object is absent do not count (their values are never used).
    """
    considered = per_frame if present is None else per_frame[present.astype(bool)]
    if len(considered) == 0:
        return per_frame[0]
    first = considered[0]
    if all(np.array_equal(first, other) for other in considered[1:]):
        return np.ascontiguousarray(first)
    return per_frame
