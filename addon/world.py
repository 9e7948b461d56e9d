"""The world's light (touches bpy): sampled once per frame by the exporter.

Cycles lights every surface with the world background, from every direction. The bake takes it as
DIRECTIONS distant lights (suns, shot at once as the library's distant set), one per cell of an
equal-area partition of the sphere: the cells of a spherical Fibonacci point set (Gonzalez 2010),
each pixel of the world going to the cell of its nearest point. A cell's light sends the power the world sends through the cell, so the world's
total is kept exactly; for a uniform world of radiance L each has irradiance L 4 pi / DIRECTIONS,
and their sum over any receiver's hemisphere is pi L within 0.02 % (docs/ACCURACY.md). Each light
casts a hard shadow, so a window throws DIRECTIONS overlapping images of itself: a soft patch.

Read node by node: a Background (or Emission) node at the World Output, its Color a value or an
Environment Texture (equirectangular, still image, its Vector unlinked or from a Mapping node that
only rotates), its Strength a value; the colour and strength may be animated. No nodes: the
world's colour. Any other world (a Sky Texture, a Mix Shader, a gradient, ...) is rendered by Cycles
into an equirectangular image in each frame where its values change, and a Sky Texture's sun disc
becomes a sun light (world_render.py). Left out with a warning: a world with a Light Path node
(what it gives light may differ from what a camera sees), an environment image without pixels.
"""
import math
from typing import Callable, List, Optional

import numpy as np

from . import images, textures, world_render
from .blender_versions import uses_nodes
from .materials import linked_node
from .scene_data import DistantLightSet, LightData, collapse_constant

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


class _Unreadable(Exception):
    """A world whose light the add-on does not read node by node: Cycles renders it."""


class WorldTrack:
    """The scene's world over the frame range: the power per cell in each frame (a colour per frame
    times the cells' share of a uniform world or of its environment image, or a rendering of the
    world, world_render.py) and the suns of its sun discs."""

    def __init__(self, scene, warn: Callable[[str], None]):
        self.world = scene.world
        self._warn = warn
        self._colors: List[np.ndarray] = []
        self._cells = fibonacci_directions(DIRECTIONS)
        self._cell_power = None    # (DIRECTIONS, 3), None: the world gives no light to the bake
        self._node = None          # the Background node whose colour and strength are read per frame
        self._image_color = False  # the node's Color comes from the environment image
        self._rendered = False     # Cycles renders the world (world_render.py) in each frame it changes
        self._renderer = None
        self._frame_power: List[np.ndarray] = []  # rendered: (DIRECTIONS, 3) per frame
        self._frame_suns: List[list] = []         # rendered: WorldRenderer.suns() per frame
        self._last_state = None
        if self.world is not None:
            self._choose_source()

    @property
    def light_count(self) -> int:
        if self._rendered:
            return DIRECTIONS + len(world_render.sun_discs(self.world))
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
        if any(node.bl_idname == 'ShaderNodeLightPath' for node in world.node_tree.nodes):
            self._left_out("it has a Light Path node, so the light it gives may not be what a camera sees of it")
            return
        output = world.node_tree.get_output_node('CYCLES')
        background = linked_node(output.inputs["Surface"]) if output is not None else None
        if background is None:
            return  # no shader at the output: Cycles' world is black
        try:
            self._read_nodes(background, uniform)
        except _Unreadable:
            self._node, self._cell_power, self._image_color = None, None, False
            self._rendered = True

    def _read_nodes(self, background, uniform: np.ndarray) -> None:
        """A Background node of a value or an Environment Texture, its Strength a value; raises
        _Unreadable for anything else."""
        if background.bl_idname not in ('ShaderNodeBackground', 'ShaderNodeEmission') \
                or linked_node(background.inputs["Strength"]) is not None:
            raise _Unreadable
        texture = linked_node(background.inputs["Color"])
        self._node = background
        if texture is None:
            self._cell_power = uniform
            return
        self._cell_power = self._environment_power(texture)
        self._image_color = self._cell_power is not None

    def _environment_power(self, texture) -> Optional[np.ndarray]:
        if texture.bl_idname != 'ShaderNodeTexEnvironment':
            raise _Unreadable
        image = texture.image
        if image is None:
            return np.zeros((DIRECTIONS, 3))  # Cycles reads an unset image as black
        if texture.projection != 'EQUIRECTANGULAR' or not images.is_still(image):
            raise _Unreadable
        rotation = np.eye(3)
        vector = linked_node(texture.inputs["Vector"])
        if vector is not None:
            rotation = _mapping_rotation(vector) if vector.bl_idname == 'ShaderNodeMapping' else None
            source = linked_node(vector.inputs["Vector"]) if rotation is not None else None
            if rotation is None or (source is not None and source.bl_idname != 'ShaderNodeTexCoord'):
                raise _Unreadable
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
        """Reads the light of one frame (the evaluated world, so keyframes and drivers apply)."""
        evaluated_world = self.world.evaluated_get(depsgraph) if self.world is not None else None
        if self._rendered:
            self._sample_rendered(evaluated_world, depsgraph.scene.frame_current)
            return
        if self._cell_power is None:
            return
        if self._node is None:
            self._colors.append(np.array(evaluated_world.color[:3], dtype=np.float64))
            return
        node = evaluated_world.node_tree.nodes[self._node.name]
        strength = float(node.inputs["Strength"].default_value)
        color = np.ones(3) if self._image_color else np.array(node.inputs["Color"].default_value[:3])
        self._colors.append(color * strength)

    def _sample_rendered(self, evaluated_world, frame: int) -> None:
        """Renders the world when its values differ from the frame before (always for an image
        sequence or a movie)."""
        state = world_render.world_state(evaluated_world)
        if not self._frame_power or state is None or state != self._last_state:
            try:
                if self._renderer is None:
                    self._renderer = world_render.WorldRenderer(self.world)
                power = image_cell_power(self._renderer.sky(frame), np.eye(3), self._cells)
                suns = self._renderer.suns(frame, evaluated_world)
            except RuntimeError as error:  # Cycles would not render (another render is running, say)
                self._left_out("Cycles could not render it (%s)" % str(error).strip())
                self._rendered, self._frame_power, self._frame_suns = False, [], []
                self.close()
                return
        else:
            power, suns = self._frame_power[-1], self._frame_suns[-1]
        self._last_state = state
        self._frame_power.append(power)
        self._frame_suns.append(suns)

    def close(self) -> None:
        """Removes what rendering the world made (nothing else changed); safe to call twice."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def finish(self) -> Optional[DistantLightSet]:
        """The cells that give light in some frame, as one set of suns travelling from the sky into
        the scene; None when the world gives none."""
        if self._rendered and self._frame_power:
            power = np.stack(self._frame_power)  # (F, DIRECTIONS, 3)
        elif self._cell_power is not None and self._colors:
            power = np.stack(self._colors)[:, None, :] * self._cell_power[None, :, :]
        else:
            return None
        intensity = np.maximum(power, 0.0).astype(np.float32)
        lit = intensity.any(axis=(0, 2))
        if not lit.any():
            return None
        return DistantLightSet(name="world '%s'" % self.world.name, directions=(-self._cells[lit]).astype(np.float32),
                               intensity=collapse_constant(np.ascontiguousarray(intensity[:, lit])))

    def suns(self) -> List[LightData]:
        """A sun light for each sun disc of a rendered world that shines in some frame."""
        lights = []
        for index in range(len(self._frame_suns[0]) if self._frame_suns else 0):
            name = self._frame_suns[0][index][0]
            towards = np.stack([suns[index][1] for suns in self._frame_suns])
            intensity = np.maximum(np.stack([suns[index][2] for suns in self._frame_suns]), 0.0).astype(np.float32)
            if not intensity.any():
                continue
            direction = collapse_constant((-towards).astype(np.float32))
            lights.append(LightData(name="the sun of world '%s' ('%s')" % (self.world.name, name), type='SUN',
                                    position=np.zeros(direction.shape, dtype=np.float32), direction=direction,
                                    intensity=collapse_constant(intensity)))
        return lights
