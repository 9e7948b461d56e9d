"""The world's light (touches bpy): sampled once per frame by the exporter.

Cycles lights every surface with the world background, from every direction. The bake takes it as
DIRECTIONS distant lights (suns, shot at once as the library's distant set), one per cell of an
equal-area partition of the sphere: the cells of a spherical Fibonacci point set (Gonzalez 2010),
each pixel of the world going to the cell of its nearest point. A cell's light sends the power the world sends through the cell, so the world's
total is kept exactly; for a uniform world of radiance L each has irradiance L 4 pi / DIRECTIONS,
and their sum over any receiver's hemisphere is pi L within 0.02 % (docs/ACCURACY.md). Each light
casts a hard shadow, so a window throws DIRECTIONS overlapping images of itself: a soft patch.

Supported: a Background (or Emission) node at the World Output, its Color a value or an
Environment Texture (equirectangular, still image, its Vector unlinked or from a Mapping node that
only rotates), its Strength a value; the colour and strength may be animated. No nodes: the
world's colour. Anything else is left out with a warning that says so.
"""
import math
from typing import Callable, List, Optional

import numpy as np

from . import images, textures
from .blender_versions import uses_nodes
from .materials import linked_node
from .scene_data import DistantLightSet, collapse_constant

DIRECTIONS = 2048
_MAX_IMAGE_WIDTH = 256  # an environment image is averaged down to this before it is split in cells


def fibonacci_directions(count: int) -> np.ndarray:
    """(count, 3) unit vectors, each the centre of an equal-area cell of the sphere."""
    index = np.arange(count, dtype=np.float64) + 0.5
    z = 1.0 - 2.0 * index / count
    phi = math.pi * (1.0 + math.sqrt(5.0)) * index
    radius = np.sqrt(1.0 - z * z)
    return np.stack([radius * np.cos(phi), radius * np.sin(phi), z], axis=1)


def _nearest_cell(vectors: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The index of the nearest cell centre of each unit vector, in chunks (memory stays small)."""
    nearest = np.empty(len(vectors), dtype=np.int64)
    for start in range(0, len(vectors), 8192):
        nearest[start:start + 8192] = np.argmax(vectors[start:start + 8192] @ cells.T, axis=1)
    return nearest


def _sum_rows(values: np.ndarray, groups: int, axis: int) -> np.ndarray:
    """values summed over `groups` nearly equal runs along axis."""
    edges = np.linspace(0, values.shape[axis], groups + 1).astype(np.int64)[:-1]
    return np.add.reduceat(values, edges, axis=axis)


def bilinear_upsample(rgb: np.ndarray, width: int) -> np.ndarray:
    """rgb resampled at (width, width / 2) pixels as Cycles' Linear interpolation reads it: between
    pixel centres, wrapping around in u and clamped at the poles, before an sRGB image is decoded.
    Interpolated encoded values decode darker than the pixels' mean, so a small image sends less
    light than its pixels would (2.5 % of the red on blend_fixtures/environment.blend's ground)."""
    height = width // 2
    u, v = np.meshgrid((np.arange(width) + 0.5) / width, (np.arange(height) + 0.5) / height)
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    return textures.lookup(rgb.astype(np.float64), uv, closest=False, repeat=(True, False)).reshape(height, width, 3)


def image_cell_power(rgb: np.ndarray, rotation: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The power per unit strength an equirectangular image sends through each cell, (len(cells), 3):
    the sum of radiance times solid angle of the pixels whose direction falls in it. rotation takes
    a world direction to the image's (Cycles' mapping: u = 1/2 - atan2(y, x) / 2 pi,
    v = 1 - acos(z) / pi, row 0 at the nadir)."""
    height, width = rgb.shape[:2]
    # A pixel row's solid angle: 2 pi / width times the difference of cos(theta) at its edges.
    z_edges = np.cos(math.pi * (1.0 - np.arange(height + 1) / height))
    row_solid_angle = (z_edges[1:] - z_edges[:-1]) * (2.0 * math.pi / width)
    weighted = rgb.astype(np.float64) * row_solid_angle[:, None, None]
    columns, rows = min(width, _MAX_IMAGE_WIDTH), min(height, _MAX_IMAGE_WIDTH // 2)
    power = _sum_rows(_sum_rows(weighted, rows, 0), columns, 1)
    u = (np.arange(columns) + 0.5) / columns
    row_edges = np.linspace(0, height, rows + 1).astype(np.int64)
    z = 0.5 * (z_edges[row_edges[:-1]] + z_edges[row_edges[1:]])
    phi = math.pi - 2.0 * math.pi * u
    sine = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    image_directions = np.stack(np.broadcast_arrays(sine[:, None] * np.cos(phi)[None, :],
                                                    sine[:, None] * np.sin(phi)[None, :], z[:, None]), axis=-1)
    world_directions = image_directions.reshape(-1, 3) @ rotation  # rows: rotation^T d, image to world
    cell_power = np.zeros((len(cells), 3))
    np.add.at(cell_power, _nearest_cell(world_directions, cells), power.reshape(-1, 3))
    return cell_power


def _mapping_rotation(node) -> Optional[np.ndarray]:
    """The 3x3 matrix a Mapping node applies to directions, or None when it does more than rotate."""
    import mathutils  # Blender's; imported here so the rest of the module reads without it
    inputs = node.inputs
    location = np.array(inputs["Location"].default_value) if "Location" in inputs else np.zeros(3)
    scale = np.array(inputs["Scale"].default_value) if "Scale" in inputs else np.ones(3)
    if node.vector_type not in ('POINT', 'TEXTURE') or any(s.is_linked for s in inputs[1:]) \
            or np.any(location != 0.0) or np.any(scale != scale[0]) or scale[0] <= 0.0:
        return None
    rotation = np.array(mathutils.Euler(inputs["Rotation"].default_value, 'XYZ').to_matrix())
    return rotation if node.vector_type == 'POINT' else rotation.T


class WorldTrack:
    """The scene's world over the frame range: a colour per frame, and the world's power per cell
    for a unit colour (the cells' share of a uniform world, or of its environment image)."""

    def __init__(self, scene, warn: Callable[[str], None]):
        self.world = scene.world
        self._warn = warn
        self._colors: List[np.ndarray] = []
        self._cells = fibonacci_directions(DIRECTIONS)
        self._cell_power = None    # (DIRECTIONS, 3), None: the world gives no light to the bake
        self._node = None          # the Background node whose colour and strength are read per frame
        self._image_color = False  # the node's Color comes from the environment image
        if self.world is not None:
            self._choose_source()

    @property
    def light_count(self) -> int:
        return DIRECTIONS if self._cell_power is not None else 0

    def _left_out(self, why: str) -> None:
        self._warn("the world '%s' is left out of the bake: %s" % (self.world.name, why))

    def _choose_source(self) -> None:
        world = self.world
        visibility = getattr(world, "cycles_visibility", None)
        if visibility is not None and not visibility.diffuse:
            return  # Cycles' world does not light diffuse surfaces then
        uniform = np.full((DIRECTIONS, 3), 4.0 * math.pi / DIRECTIONS)
        if not uses_nodes(world) or world.node_tree is None:
            self._cell_power = uniform
            return
        output = world.node_tree.get_output_node('CYCLES')
        background = linked_node(output.inputs["Surface"]) if output is not None else None
        if background is None:
            return  # no shader at the output: Cycles' world is black
        if background.bl_idname not in ('ShaderNodeBackground', 'ShaderNodeEmission'):
            self._left_out("its surface is a '%s' node; only a Background node is read" % background.name)
            return
        if linked_node(background.inputs["Strength"]) is not None:
            self._left_out("the Strength of '%s' is linked; only a value is read" % background.name)
            return
        texture = linked_node(background.inputs["Color"])
        self._node = background
        if texture is None:
            self._cell_power = uniform
            return
        self._cell_power = self._environment_power(texture)
        self._image_color = self._cell_power is not None

    def _environment_power(self, texture) -> Optional[np.ndarray]:
        if texture.bl_idname != 'ShaderNodeTexEnvironment':
            self._left_out("the Color of '%s' comes from a '%s' node; only a value or an Environment Texture "
                           "is read" % (self._node.name, texture.name))
            return None
        image = texture.image
        if image is None:
            return np.zeros((DIRECTIONS, 3))  # Cycles reads an unset image as black
        if texture.projection != 'EQUIRECTANGULAR' or not images.is_still(image):
            self._left_out("'%s' is not a still equirectangular image" % texture.name)
            return None
        rotation = np.eye(3)
        vector = linked_node(texture.inputs["Vector"])
        if vector is not None:
            rotation = _mapping_rotation(vector) if vector.bl_idname == 'ShaderNodeMapping' else None
            source = linked_node(vector.inputs["Vector"]) if rotation is not None else None
            if rotation is None or (source is not None and source.bl_idname != 'ShaderNodeTexCoord'):
                self._left_out("the Vector of '%s' is not a Mapping node that only rotates" % texture.name)
                return None
        stored = images.stored_rgb(image)
        if stored is None:
            self._left_out("the image '%s' of '%s' has no pixels (is its file missing?)" % (image.name, texture.name))
            return None
        rgb, encoded = stored
        if texture.interpolation != 'Closest' and rgb.shape[1] < _MAX_IMAGE_WIDTH:
            rgb = bilinear_upsample(rgb, _MAX_IMAGE_WIDTH)  # Cubic and Smart: close to Linear at this scale
        if encoded:
            rgb = images.srgb_to_linear(rgb)
        return image_cell_power(rgb, rotation, self._cells)

    def sample(self, depsgraph) -> None:
        """Reads the colour of one frame (the evaluated world, so keyframes and drivers apply)."""
        if self._cell_power is None:
            return
        evaluated_world = self.world.evaluated_get(depsgraph)
        if self._node is None:
            self._colors.append(np.array(evaluated_world.color[:3], dtype=np.float64))
            return
        node = evaluated_world.node_tree.nodes[self._node.name]
        strength = float(node.inputs["Strength"].default_value)
        color = np.ones(3) if self._image_color else np.array(node.inputs["Color"].default_value[:3])
        self._colors.append(color * strength)

    def finish(self) -> Optional[DistantLightSet]:
        """The cells that give light in some frame, as one set of suns travelling from the sky into
        the scene; None when the world gives none."""
        if self._cell_power is None or not self._colors:
            return None
        colors = np.stack(self._colors)  # (F, 3)
        intensity = np.maximum(colors[:, None, :] * self._cell_power[None, :, :], 0.0).astype(np.float32)
        lit = intensity.any(axis=(0, 2))
        if not lit.any():
            return None
        return DistantLightSet(name="world '%s'" % self.world.name, directions=(-self._cells[lit]).astype(np.float32),
                               intensity=collapse_constant(np.ascontiguousarray(intensity[:, lit])))
