"""Per-material diffuse reflectance and emitted radiance from Cycles-style node trees (touches bpy).

Supported: Principled BSDF (Base Color; Emission x Emission Strength), Diffuse BSDF, Emission,
Add Shader, Mix Shader; color inputs given as values, RGB nodes or image textures (the image's
average color). An earlier bake's light group is seen through: its input is the material as it
was. Anything else falls back to a diffuse gray of FALLBACK_REFLECTANCE with a warning naming the
material. Values animated by keyframes or drivers are read from the evaluated material, so the
caller samples animated materials once per frame.
"""
from dataclasses import dataclass
from typing import Callable, Dict, Optional, Tuple

import numpy as np

from . import images
from .blender_versions import uses_nodes
from .display_names import LIGHT_GROUP_MARKER

FALLBACK_REFLECTANCE = 0.8
_GRAY = np.full(3, FALLBACK_REFLECTANCE, dtype=np.float32)
_BLACK = np.zeros(3, dtype=np.float32)

Surface = Tuple[np.ndarray, np.ndarray]  # (reflectance RGB, emitted radiance RGB)


@dataclass(frozen=True)
class BaseTexture:
    """An image texture that is a material's whole reflectance, read per face (textures.py)."""
    image: object       # bpy.types.Image
    uv_map: str         # "" for the mesh's active render UV map
    closest: bool       # Closest interpolation, else between pixel centres
    repeat: bool        # REPEAT extension, else the edge pixels extend


def _uv_map(texture) -> Optional[str]:
    """The UV map an Image Texture node reads ("" for the active render one), or None when its
    Vector comes from anything but a UV Map node or Texture Coordinate's UV output."""
    if texture.projection != 'FLAT' or not images.is_still(texture.image):
        return None
    vector = texture.inputs["Vector"]
    if not vector.is_linked:
        return ""
    link = vector.links[0]
    source = linked_node(vector)
    if source is None:
        return None
    if source.bl_idname == 'ShaderNodeUVMap':
        return source.uv_map
    if source.bl_idname == 'ShaderNodeTexCoord' and link.from_socket.name == "UV" and source.object is None:
        return ""
    return None


def has_animation(datablock) -> bool:
    """Whether keyframes or drivers can change the datablock (None or one without animation: no)."""
    animation = getattr(datablock, "animation_data", None)
    return animation is not None and (animation.action is not None or len(animation.drivers) > 0)


def is_animated(material) -> bool:
    """Whether keyframes or drivers can change the material over the frame range."""
    return has_animation(material) or has_animation(material.node_tree)


def linked_node(socket):
    """The node feeding an input socket through reroutes, or None when unlinked (or muted)."""
    while socket.is_linked:
        link = socket.links[0]
        if link.is_muted or not link.is_valid:
            return None
        node = link.from_node
        if node.bl_idname != 'NodeReroute':
            return node
        socket = node.inputs[0]
    return None


def reflectance_socket(material):
    """The input that is the material's whole reflectance: the Base Color of a Principled BSDF
    or the Color of a Diffuse BSDF at its output (through an earlier bake's light group), or
    None for other trees."""
    if material is None or not uses_nodes(material) or material.node_tree is None:
        return None
    output = material.node_tree.get_output_node('CYCLES')
    node = linked_node(output.inputs["Surface"]) if output is not None else None
    while node is not None and node.bl_idname == 'ShaderNodeGroup' and node.node_tree is not None \
            and LIGHT_GROUP_MARKER in node.node_tree:
        node = linked_node(node.inputs[0])
    if node is None:
        return None
    if node.bl_idname == 'ShaderNodeBsdfPrincipled':
        return node.inputs["Base Color"]
    if node.bl_idname == 'ShaderNodeBsdfDiffuse':
        return node.inputs["Color"]
    return None


class MaterialReader:
    """Reads surfaces; warn(message) is called once per problem (the caller deduplicates)."""

    def __init__(self, warn: Callable[[str], None]):
        self._warn = warn
        self._image_averages: Dict[str, np.ndarray] = {}
        self._stored_images: Dict[str, Optional[Tuple[np.ndarray, bool]]] = {}

    def surface(self, material) -> Surface:
        """The (reflectance, emission) of an evaluated material, or the fallback for None."""
        if material is None:
            return _GRAY, _BLACK
        if not uses_nodes(material) or material.node_tree is None:
            return np.array(material.diffuse_color[:3], dtype=np.float32), _BLACK
        output = material.node_tree.get_output_node('CYCLES')
        if output is None:
            self._warn("material '%s' has no Material Output node; it reads black" % material.name)
            return _BLACK, _BLACK
        return self._shader(material, output.inputs["Surface"])

    def _unsupported(self, material, node, what: str):
        self._warn("material '%s': %s '%s' (%s) is not supported; using the fallback"
                   % (material.name, what, node.name, node.bl_idname))

    def _shader(self, material, socket) -> Surface:
        node = linked_node(socket)
        if node is None:
            return _BLACK, _BLACK  # an unlinked shader renders black in Cycles
        kind = node.bl_idname
        if kind == 'ShaderNodeGroup' and node.node_tree is not None and LIGHT_GROUP_MARKER in node.node_tree:
            return self._shader(material, node.inputs[0])  # an earlier bake's light: the material as it was
        if kind == 'ShaderNodeBsdfPrincipled':
            alpha = node.inputs["Alpha"]
            if alpha.is_linked or alpha.default_value < 1.0:
                self._warn("material '%s': the Alpha of '%s' (transparency) is not part of the bake: the surface "
                           "reflects and blocks light as if opaque" % (material.name, node.name))
            emission_input = node.inputs.get("Emission Color") or node.inputs["Emission"]  # 4.0 renamed it
            emission = self._color(material, emission_input) * self._value(material, node.inputs["Emission Strength"], 1.0)
            return self._color(material, node.inputs["Base Color"]), emission
        if kind == 'ShaderNodeBsdfDiffuse':
            return self._color(material, node.inputs["Color"]), _BLACK
        if kind == 'ShaderNodeEmission':
            return _BLACK, self._color(material, node.inputs["Color"]) * self._value(material, node.inputs["Strength"], 1.0)
        if kind == 'ShaderNodeAddShader':
            (r0, e0), (r1, e1) = self._shader(material, node.inputs[0]), self._shader(material, node.inputs[1])
            return r0 + r1, e0 + e1
        if kind == 'ShaderNodeMixShader':
            factor = float(np.clip(self._value(material, node.inputs[0], 0.5), 0.0, 1.0))
            (r0, e0), (r1, e1) = self._shader(material, node.inputs[1]), self._shader(material, node.inputs[2])
            return (1 - factor) * r0 + factor * r1, (1 - factor) * e0 + factor * e1
        self._unsupported(material, node, "shader")
        return _GRAY, _BLACK

    def _value(self, material, socket, fallback: float) -> float:
        node = linked_node(socket)
        if node is None:
            return float(socket.default_value)
        if node.bl_idname == 'ShaderNodeValue':
            return float(node.outputs[0].default_value)
        self._unsupported(material, node, "input")
        return fallback

    def _color(self, material, socket) -> np.ndarray:
        node = linked_node(socket)
        if node is None:
            return np.array(socket.default_value[:3], dtype=np.float32)
        if node.bl_idname == 'ShaderNodeRGB':
            return np.array(node.outputs[0].default_value[:3], dtype=np.float32)
        if node.bl_idname == 'ShaderNodeTexImage' and node.image is not None:
            average = self._image_average(node.image)
            if average is not None:
                if socket != reflectance_socket(material) or _uv_map(node) is None:  # else read per face
                    self._warn("material '%s': image texture '%s' approximated by its average color"
                               % (material.name, node.image.name))
                return average
        self._unsupported(material, node, "input")
        return _GRAY

    def base_texture(self, material) -> Optional[BaseTexture]:
        """The image texture that is the material's whole reflectance, when its faces can be read
        one by one (a still image on a UV map), else None."""
        socket = reflectance_socket(material)
        texture = linked_node(socket) if socket is not None else None
        if texture is None or texture.bl_idname != 'ShaderNodeTexImage' or texture.image is None:
            return None
        uv_map = _uv_map(texture)
        if uv_map is None:
            return None
        return BaseTexture(texture.image, uv_map, texture.interpolation == 'Closest', texture.extension == 'REPEAT')

    def image(self, image):
        """An image's stored pixels and whether they are sRGB-encoded (images.stored_rgb), read once."""
        key = image.name_full
        if key not in self._stored_images:
            self._stored_images[key] = images.stored_rgb(image)
        return self._stored_images[key]

    def _image_average(self, image):
        key = image.name_full
        if key not in self._image_averages:
            stored = self.image(image)  # read once for the average and the per-face means
            if stored is None:
                return None
            rgb, encoded = stored
            rgb = images.srgb_to_linear(rgb) if encoded else rgb
            self._image_averages[key] = rgb.reshape(-1, 3).mean(axis=0).astype(np.float32)
        return self._image_averages[key]
