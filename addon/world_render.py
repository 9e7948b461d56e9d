"""Worlds the bake does not read node by node, lit as Cycles lights with them (touches bpy).

Cycles itself evaluates the world: it renders a copy of it, in a scene of its own that holds only
a camera, into an equirectangular image (the Environment Texture's layout, so world.py splits it
into cells as it splits an environment image). A Sky Texture's sun disc (Nishita) is half a degree
across and holds most of the sky's light: no cell resolves it, so it is rendered apart, through a
narrow camera aimed at it, with the disc on and off; the difference, integrated over the camera's
pixels, is the sun's irradiance, and the sun becomes a sun light (a hard shadow, as a 0.5 degree
disc nearly casts). The equirectangular image is rendered with every disc off.

Nothing of the user's scene changes: the world is copied, and the copies, the scene, its camera,
the images read and the files written are removed when the renderer closes (Blender keeps its
Render Result image, as after any render).
"""
import math
import os
import sys
import tempfile
from contextlib import contextmanager
from typing import List, Optional, Tuple

import numpy as np

from .blender_versions import uses_nodes

SKY_WIDTH = 512        # the equirectangular render, (SKY_WIDTH, SKY_WIDTH / 2) pixels
SKY_SAMPLES = 4        # per pixel, box-filtered: the pixel's mean over its solid angle
SUN_WIDTH = 128        # the narrow camera's image, square
SUN_SAMPLES = 4
SUN_FIELD = 2.0        # the narrow camera's field of view, in sun diameters: the disc and its edge


def sun_discs(world) -> list:
    """The world's Sky Texture nodes that draw a sun disc."""
    if not uses_nodes(world) or world.node_tree is None:
        return []
    return [node for node in world.node_tree.nodes
            if node.bl_idname == 'ShaderNodeTexSky' and node.sky_type == 'NISHITA' and node.sun_disc]


def sun_direction(node) -> np.ndarray:
    """The unit vector towards a Sky Texture's sun (as Cycles places it: elevation above the
    horizon, rotation about the zenith from +y towards +x)."""
    elevation, rotation = node.sun_elevation, node.sun_rotation
    return np.array([math.cos(elevation) * math.sin(rotation), math.cos(elevation) * math.cos(rotation),
                     math.sin(elevation)])


@contextmanager
def _render_log_discarded():
    """Cycles prints its progress for every render on standard output (dozens of lines): the user's
    console and the headless bake's output keep only the bake's own lines. Errors still go to
    standard error."""
    sys.stdout.flush()
    saved, discard = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(discard, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(discard)


class WorldRenderer:
    """Renders a world's light frame by frame. Use as a context manager: leaving it removes all it
    made."""

    def __init__(self, world):
        import bpy
        self._bpy = bpy
        self._folder = tempfile.TemporaryDirectory(prefix="animrad_world_")
        self.scene = self._camera = self.world_with_discs = self.world_without_discs = None
        try:
            self.scene = bpy.data.scenes.new("Animated Radiosity world")
            self._configure(self.scene)
            self.world_with_discs = self._copy(world)
            self.world_without_discs = self._copy(world)
            for node in sun_discs(self.world_without_discs):
                node.sun_disc = False
            self._discs = [node.name for node in sun_discs(self.world_with_discs)]
            self._camera = self._new_camera()
        except BaseException:
            self.close()
            raise

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()

    def close(self) -> None:
        """Removes what the renderer made; safe to call twice."""
        bpy = self._bpy
        if self._camera is not None:
            camera_data = self._camera.data
            bpy.data.objects.remove(self._camera)
            bpy.data.cameras.remove(camera_data)
            self._camera = None
        if self.scene is not None:
            bpy.data.scenes.remove(self.scene)
            self.scene = None
        for name in ("world_with_discs", "world_without_discs"):
            if getattr(self, name) is not None:
                bpy.data.worlds.remove(getattr(self, name))
                setattr(self, name, None)
        self._folder.cleanup()

    def _copy(self, world):
        copy = world.copy()
        copy.cycles.sampling_method = 'NONE'  # only camera rays: no importance map to build
        copy.cycles_visibility.camera = True
        return copy

    @staticmethod
    def _configure(scene) -> None:
        scene.render.engine = 'CYCLES'
        scene.cycles.device = 'CPU'
        scene.cycles.use_denoising = False
        scene.cycles.use_adaptive_sampling = False
        scene.cycles.pixel_filter_type = 'BOX'
        scene.cycles.filter_width = 1.0
        scene.cycles.film_exposure = 1.0
        scene.render.film_transparent = False
        scene.render.resolution_percentage = 100
        scene.render.use_compositing = False
        scene.render.use_sequencer = False
        scene.render.image_settings.file_format = 'OPEN_EXR'
        scene.render.image_settings.color_depth = '32'

    def _new_camera(self):
        bpy = self._bpy
        data = bpy.data.cameras.new("Animated Radiosity world")
        camera = bpy.data.objects.new("Animated Radiosity world", data)
        self.scene.collection.objects.link(camera)
        self.scene.camera = camera
        return camera

    def _render(self, world, frame: int, width: int, height: int, samples: int) -> np.ndarray:
        """(height, width, 3) linear radiance, row 0 at the bottom."""
        bpy, scene = self._bpy, self.scene
        scene.world = world
        scene.frame_set(frame)
        scene.render.resolution_x, scene.render.resolution_y = width, height
        scene.cycles.samples = samples
        scene.render.filepath = os.path.join(self._folder.name, "world.exr")
        with _render_log_discarded():
            bpy.ops.render.render(write_still=True, scene=scene.name)
        image = bpy.data.images.load(scene.render.filepath, check_existing=False)
        try:
            pixels = np.empty(width * height * 4, dtype=np.float32)
            image.pixels.foreach_get(pixels)
        finally:
            bpy.data.images.remove(image)
        return pixels.reshape(height, width, 4)[:, :, :3].astype(np.float64)

    def sky(self, frame: int) -> np.ndarray:
        """The world without its sun discs as an equirectangular image (world.py's layout)."""
        data = self._camera.data
        data.type = 'PANO'
        if hasattr(data, "panorama_type"):
            data.panorama_type = 'EQUIRECTANGULAR'
        else:  # Blender 3
            data.cycles.panorama_type = 'EQUIRECTANGULAR'
        # Turned so the image's centre looks along +x with +z up: u = 1/2 - atan2(y, x) / 2 pi.
        self._camera.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)
        self._camera.location = (0.0, 0.0, 0.0)
        return self._render(self.world_without_discs, frame, SKY_WIDTH, SKY_WIDTH // 2, SKY_SAMPLES)

    def suns(self, frame: int, evaluated_world) -> List[Tuple[str, np.ndarray, np.ndarray]]:
        """Per sun disc of the world in this frame: (node name, unit vector towards it, its
        irradiance at normal incidence as RGB). The sun's place is read from the user's evaluated
        world, since only a render evaluates the copies' animation."""
        import mathutils
        suns = []
        for name in self._discs:
            node = evaluated_world.node_tree.nodes[name]
            direction, size = sun_direction(node), max(node.sun_size, 1e-4)
            data = self._camera.data
            data.type = 'PERSP'
            data.sensor_fit = 'HORIZONTAL'
            data.angle = SUN_FIELD * size
            self._camera.rotation_euler = mathutils.Vector(direction).to_track_quat('-Z', 'Y').to_euler()
            disc = (self._render(self.world_with_discs, frame, SUN_WIDTH, SUN_WIDTH, SUN_SAMPLES)
                    - self._render(self.world_without_discs, frame, SUN_WIDTH, SUN_WIDTH, SUN_SAMPLES))
            suns.append((name, direction, narrow_view_irradiance(disc, data.angle)))
        return suns


def narrow_view_irradiance(radiance: np.ndarray, field: float) -> np.ndarray:
    """The irradiance along a square perspective camera's axis from the radiance of its pixels:
    each pixel's radiance times its solid angle and its cosine to the axis."""
    width = radiance.shape[1]
    half = math.tan(field / 2.0)
    offsets = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * half
    squared = 1.0 + offsets[None, :] ** 2 + offsets[:, None] ** 2
    weight = (2.0 * half / width) ** 2 / squared ** 2  # solid angle (1/r^3) times cosine (1/r)
    return (radiance * weight[:, :, None]).sum(axis=(0, 1))


def world_state(world) -> Optional[tuple]:
    """What the world's light depends on in one (evaluated) frame, to render only when it changes;
    None when that cannot be told from its values (an image sequence or movie)."""
    values = [tuple(world.color)]
    if uses_nodes(world) and world.node_tree is not None:
        for node in world.node_tree.nodes:
            image = getattr(node, "image", None)
            if image is not None and image.source in ('SEQUENCE', 'MOVIE'):
                return None
            for socket in node.inputs:
                value = getattr(socket, "default_value", None)
                values.append(tuple(value) if hasattr(value, "__len__") else value)
            for prop in node.bl_rna.properties:
                if not prop.is_readonly and prop.type in ('BOOLEAN', 'INT', 'FLOAT', 'ENUM', 'STRING'):
                    value = getattr(node, prop.identifier)
                    values.append(tuple(value) if hasattr(value, "__len__") and prop.type != 'STRING' else value)
    return tuple(values)
