"""Writes bake results into the .blend (touches bpy), transactionally, and removes them.

Per baked mesh object: one FLOAT_COLOR CORNER attribute per frame, radiosity_NNNN, or compact
storage (compact_storage.py: each corner's element, and two carriers of the elements' images and
the frames' weights and kept values), plus a "radiosity" attribute that a Geometry Nodes modifier
("Radiosity Display", display_group.py) overwrites with the current frame's values at evaluation
time, so playback and renders follow the frame without the add-on installed. Where the object's
modifiers give it other corners than its mesh, what is per corner is in a carrier instead
(carriers.py), which the display modifier reads. Each of the
object's materials gets a "Radiosity Light" shader group before its Material Output that shows
the baked light on baked objects and the material as it was on others. If anything fails midway
every change is undone.
"""
from typing import Dict, List, NamedTuple, Optional, Set

import bpy
import numpy as np

from .display_names import (BACK_DISPLAY_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE, BAKED_FLAG_ATTRIBUTE, BAKED_MATERIAL_NAME,
                            DISPLAY_ATTRIBUTE, DISPLAY_GROUP_NAME, DISPLAY_MATERIAL_NAME, DISPLAY_MODIFIER_NAME,
                            LIGHT_ATTRIBUTE, LIGHT_GROUP_MARKER, LIGHT_GROUP_NAME, LIGHT_SWITCH_NODE,
                            TEXTURED_FLAG_ATTRIBUTE, frame_attribute, is_bake_attribute)
from .storage_names import (ELEMENT_ATTRIBUTE, ELEMENTS_SUFFIX, FRAMES_SUFFIX, frames_attribute, image_attribute,
                            slot_attribute)
from . import carriers, compact_storage, materials
from .display_group import (DISPLAY_GROUP_VERSION, DISPLAY_GROUP_MARKER, IMAGE_COUNT_INPUTS, build_display_group,
                            group_input_identifier, new_group_socket, node_maker)
from .blender_versions import set_uses_nodes, uses_nodes
from .scene_data import BakeError, EvaluatedSurface

_LIGHT_GROUP_VERSION = 3                   # the same for the shader group (LIGHT_GROUP_MARKER); 2: backs; 3: textures
_CREATED_MARKER = "animrad_created"        # on a material the bake made for objects without one
_NODES_MARKER = "animrad_enabled_nodes"    # on a material whose nodes the bake switched on
_ADDED_SLOT_MARKER = "animrad_added_slot"  # on a mesh that got its only material slot from the bake
_SET_ASIDE_PREFIX = ".radiosity_previous_"
# The display computes a point's index on the frames' carrier in float32 (3.4's Math nodes), exact
# below 2^24; an object whose frames would need more is stored per frame.
_EXACT_FLOAT_INDEX = 1 << 24
# Bytes in the file: an RGBA float value (a frame's corner, an image's or a run's point), an INT
# attribute's value, a carrier's point (Blender 3.4's vertex), a carrier's object, mesh and layers.
_PER_FRAME_BYTES, _INDEX_BYTES, _POINT_BYTES, _CARRIER_BYTES = 16, 4, 16, 4096
# Compact storage, exact only to its bound, is used where it at least halves an object's light.
_LEAST_SAVING = 2


def _is_ours(name: str) -> bool:
    """An attribute a bake writes on a mesh."""
    return is_bake_attribute(name) or name == ELEMENT_ATTRIBUTE


# Fault injection for tests/blender/test_faults.py: when set, called as hook(mesh name, attribute
# name) after every attribute is written, so a test can fail the write midway and check the rollback.
after_attribute_written = None


def _current_group(transaction, name: str, marker: str, version: int, build):
    """Our node group of that name at the current version, built when missing or outdated."""
    existing = bpy.data.node_groups.get(name)
    if existing is not None and existing.get(marker) == version and existing.library is None:
        return existing
    group = build()
    group[marker] = version
    transaction.created_groups.append((group, name))
    return group


def _display_group(transaction):
    return _current_group(transaction, DISPLAY_GROUP_NAME, DISPLAY_GROUP_MARKER, DISPLAY_GROUP_VERSION,
                          build_display_group)


# --- Baked light in the materials ----------------------------------------------------------------

def _baked_emission(nodes, links, x, texture=None, textured=None):
    """Emission (strength 1) of the baked light on front faces and on back faces (present on open
    surfaces only; a closed mesh's back faces are never seen): "radiosity" (and "radiosity_back"),
    or, given the sockets texture and textured, where the factor textured is 1 the incoming light
    "radiosity_light" (and its back) times the texture color, per pixel. The output socket."""
    sides = nodes.new('ShaderNodeMixShader')
    sides.location = (x, -100)
    geometry = nodes.new('ShaderNodeNewGeometry')
    geometry.location = (x - 250, 0)
    links.new(geometry.outputs["Backfacing"], sides.inputs["Fac"])
    node = node_maker(nodes)
    for index, (outgoing, incoming) in enumerate(((DISPLAY_ATTRIBUTE, LIGHT_ATTRIBUTE),
                                                  (BACK_DISPLAY_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE))):
        y = -300 - 400 * index
        baked = node('ShaderNodeAttribute', x - 1250, y, attribute_type='GEOMETRY', attribute_name=outgoing)
        emission = node('ShaderNodeEmission', x - 250, y)
        emission.inputs["Strength"].default_value = 1.0
        links.new(emission.outputs["Emission"], sides.inputs[1 + index])
        if texture is None:
            links.new(baked.outputs["Color"], emission.inputs["Color"])
            continue
        light = node('ShaderNodeAttribute', x - 1250, y - 200, attribute_type='GEOMETRY', attribute_name=incoming)
        # baked + textured * (light * texture - baked): vector math, the same nodes in every version
        lit = node('ShaderNodeVectorMath', x - 1000, y - 200, operation='MULTIPLY')
        change = node('ShaderNodeVectorMath', x - 800, y - 100, operation='SUBTRACT')
        scaled = node('ShaderNodeVectorMath', x - 600, y - 100, operation='SCALE')
        color = node('ShaderNodeVectorMath', x - 400, y, operation='ADD')
        links.new(light.outputs["Color"], lit.inputs[0])
        links.new(texture, lit.inputs[1])
        links.new(lit.outputs["Vector"], change.inputs[0])
        links.new(baked.outputs["Color"], change.inputs[1])
        links.new(change.outputs["Vector"], scaled.inputs[0])
        links.new(textured, scaled.inputs["Scale"])
        links.new(baked.outputs["Color"], color.inputs[0])
        links.new(scaled.outputs["Vector"], color.inputs[1])
        links.new(color.outputs["Vector"], emission.inputs["Color"])
    return sides.outputs["Shader"]


def _build_light_group():
    """Shader -> Mix Shader(Shader, Emission of "radiosity", factor "radiosity_baked" x switch): the
    baked light where the object has a bake and the switch is 1, the shader unchanged elsewhere.
    A material whose image texture the bake read face by face links the texture's color to
    "Texture" and sets "Uses Texture" to 1: where the object's bake holds its incoming light
    ("radiosity_textured"), the emission is that light times the texture, per pixel."""
    group = bpy.data.node_groups.new(LIGHT_GROUP_NAME, 'ShaderNodeTree')
    new_group_socket(group, 'INPUT', 'NodeSocketShader', "Shader")
    new_group_socket(group, 'INPUT', 'NodeSocketColor', "Texture").default_value = (1.0, 1.0, 1.0, 1.0)
    new_group_socket(group, 'INPUT', 'NodeSocketFloat', "Uses Texture")
    new_group_socket(group, 'OUTPUT', 'NodeSocketShader', "Shader")
    nodes, links = group.nodes, group.links

    node = node_maker(nodes)
    group_in = node('NodeGroupInput', -600, 100)
    flag = node('ShaderNodeAttribute', -600, 300, attribute_type='GEOMETRY', attribute_name=BAKED_FLAG_ATTRIBUTE)
    switch = node('ShaderNodeValue', -600, 500, name=LIGHT_SWITCH_NODE, label=LIGHT_SWITCH_NODE)
    switch.outputs[0].default_value = 1.0
    factor = node('ShaderNodeMath', -350, 400, operation='MULTIPLY')
    textured_flag = node('ShaderNodeAttribute', -1900, -100, attribute_type='GEOMETRY',
                         attribute_name=TEXTURED_FLAG_ATTRIBUTE)
    textured = node('ShaderNodeMath', -1700, -100, operation='MULTIPLY')
    links.new(textured_flag.outputs["Fac"], textured.inputs[0])
    links.new(group_in.outputs["Uses Texture"], textured.inputs[1])
    mix = node('ShaderNodeMixShader', -100, 100)
    group_out = node('NodeGroupOutput', 150, 100)
    links.new(flag.outputs["Fac"], factor.inputs[0])
    links.new(switch.outputs[0], factor.inputs[1])
    links.new(factor.outputs[0], mix.inputs["Fac"])
    links.new(group_in.outputs["Shader"], mix.inputs[1])
    links.new(_baked_emission(nodes, links, -350, group_in.outputs["Texture"], textured.outputs[0]), mix.inputs[2])
    links.new(mix.outputs["Shader"], group_out.inputs["Shader"])
    return group


def _light_group(transaction):
    return _current_group(transaction, LIGHT_GROUP_NAME, LIGHT_GROUP_MARKER, _LIGHT_GROUP_VERSION,
                          _build_light_group)


def light_switch():
    """The socket holding the shared switch (1 baked light, 0 the materials as they were), or None."""
    group = bpy.data.node_groups.get(LIGHT_GROUP_NAME)
    if group is None or group.get(LIGHT_GROUP_MARKER) is None or LIGHT_SWITCH_NODE not in group.nodes:
        return None
    return group.nodes[LIGHT_SWITCH_NODE].outputs[0]


def _is_light_node(node) -> bool:
    return node.bl_idname == 'ShaderNodeGroup' and node.node_tree is not None \
        and node.node_tree.get(LIGHT_GROUP_MARKER) is not None


def _light_nodes(material):
    if material.node_tree is None:
        return []
    return [node for node in material.node_tree.nodes if _is_light_node(node)]


def _render_outputs(tree):
    """The Material Output nodes that Cycles and Eevee render (one node, or one each)."""
    outputs = []
    for target in ('CYCLES', 'EEVEE'):
        output = tree.get_output_node(target)
        if output is not None and output not in outputs:
            outputs.append(output)
    return outputs


def _texture_color(material):
    """The output feeding the material's whole reflectance (its image texture's color)."""
    socket = materials.reflectance_socket(material)
    return socket.links[0].from_socket if socket is not None and socket.is_linked else None


def _use_texture(tree, node, texture) -> None:
    """Links the texture's color to the group node (texture None: unlinks it)."""
    for link in list(node.inputs["Texture"].links):
        tree.links.remove(link)
    if texture is not None:
        tree.links.new(texture, node.inputs["Texture"])
    node.inputs["Uses Texture"].default_value = 1.0 if texture is not None else 0.0


def _insert_light(transaction, material, group, textured: bool) -> None:
    """Puts the group between each rendered Material Output and the shader feeding it; the group's
    own input link keeps the original one (socket and mute state), so removal needs no other record.
    textured: the bake read the material's image texture face by face, so the group gets its color."""
    tree = material.node_tree
    texture = _texture_color(material) if textured else None
    for output in _render_outputs(tree):
        surface = output.inputs["Surface"]
        feeding = surface.links[0] if surface.is_linked else None
        if feeding is not None and _is_light_node(feeding.from_node):  # baked before: never stack
            if feeding.from_node.node_tree != group:
                transaction.retargeted.append((material, feeding.from_node.name, feeding.from_node.node_tree))
                feeding.from_node.node_tree = group
            _use_texture(tree, feeding.from_node, texture)
            continue
        node = tree.nodes.new('ShaderNodeGroup')
        node.node_tree = group
        node.label = LIGHT_GROUP_NAME
        node.location = (output.location.x, output.location.y + 180)
        transaction.inserted.append((material, node.name))
        if feeding is not None:
            source, muted = feeding.from_socket, feeding.is_muted
            tree.links.remove(feeding)
            tree.links.new(source, node.inputs[0]).is_muted = muted
        tree.links.new(node.outputs[0], surface)
        _use_texture(tree, node, texture)


def _take_out_light(material, node) -> None:
    """Removes one inserted group node, linking its input's source where its output went."""
    tree = material.node_tree
    feeding = node.inputs[0].links[0] if node.inputs[0].is_linked else None
    source, muted = (feeding.from_socket, feeding.is_muted) if feeding is not None else (None, False)
    targets = [link.to_socket for link in node.outputs[0].links]
    tree.nodes.remove(node)
    if source is not None:
        for target in targets:
            tree.links.new(source, target).is_muted = muted


def _enable_nodes(transaction, material) -> None:
    """Gives a material without nodes the trees each engine renders it with, so the group has a
    shader to take and the material keeps its look: Cycles a Diffuse BSDF of its viewport color,
    Eevee a Principled BSDF of its color, metallic, roughness and specular."""
    set_uses_nodes(material, True)
    transaction.enabled_nodes.append(material)
    material[_NODES_MARKER] = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    diffuse = nodes.new('ShaderNodeBsdfDiffuse')
    diffuse.inputs["Color"].default_value = material.diffuse_color
    principled = nodes.new('ShaderNodeBsdfPrincipled')
    principled.inputs["Base Color"].default_value = material.diffuse_color
    principled.inputs["Metallic"].default_value = material.metallic
    principled.inputs["Roughness"].default_value = material.roughness
    specular = principled.inputs.get("Specular") or principled.inputs["Specular IOR Level"]  # 4.0 renamed it
    specular.default_value = material.specular_intensity
    for y, (shader, target) in enumerate(((diffuse, 'CYCLES'), (principled, 'EEVEE'))):
        output = nodes.new('ShaderNodeOutputMaterial')
        output.target = target
        shader.location, output.location = (-300, -400 * y), (100, -400 * y)
        links.new(shader.outputs[0], output.inputs["Surface"])


def _disable_nodes(material) -> None:
    # Where materials always use nodes (5.0+), the trees made from the material's colors stay: they
    # render it as it looked without nodes.
    if set_uses_nodes(material, False):
        material.node_tree.nodes.clear()
    del material[_NODES_MARKER]


def _baked_material(transaction):
    """The material for baked objects without one: diffuse gray 0.8, what Cycles renders and the
    export reads for a missing material."""
    material = next((m for m in bpy.data.materials if m.get(_CREATED_MARKER) and m.library is None), None)
    if material is not None:
        return material
    material = bpy.data.materials.new(BAKED_MATERIAL_NAME)
    material[_CREATED_MARKER] = True
    transaction.created_materials.append(material)
    set_uses_nodes(material, True)
    nodes = material.node_tree.nodes
    nodes.clear()
    shader = nodes.new('ShaderNodeBsdfDiffuse')
    shader.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    output = nodes.new('ShaderNodeOutputMaterial')
    shader.location, output.location = (-300, 0), (100, 0)
    material.node_tree.links.new(shader.outputs[0], output.inputs["Surface"])
    return material


def _fill_slots(transaction, obj) -> None:
    """A material for each empty slot, and a slot for an object without any."""
    if not obj.material_slots:
        obj.data.materials.append(_baked_material(transaction))
        obj.data[_ADDED_SLOT_MARKER] = True
        transaction.added_slots.append(obj)
        return
    for index, slot in enumerate(obj.material_slots):
        if slot.material is None:
            slot.material = _baked_material(transaction)
            transaction.filled_slots.append((obj, index))


def _remove_added_slot(obj) -> None:
    # Not mesh.materials.pop(): it leaves the object's slot count as it was (3.4).
    obj.active_material_index = len(obj.material_slots) - 1
    with bpy.context.temp_override(object=obj):
        bpy.ops.object.material_slot_remove()
    del obj.data[_ADDED_SLOT_MARKER]


def _unfill_slots(obj) -> None:
    for slot in obj.material_slots:
        if slot.material is not None and slot.material.get(_CREATED_MARKER):
            slot.material = None
    if obj.data.get(_ADDED_SLOT_MARKER):
        _remove_added_slot(obj)


def _editable(material, warnings: List[str]) -> bool:
    """Whether the bake can put its light into the material; a warning says why not."""
    if material.library is not None:
        warnings.append("material '%s' is linked from %s and cannot be edited: it renders without the baked "
                        "light (Solid mode or the material override show it)"
                        % (material.name, material.library.filepath))
        return False
    if not uses_nodes(material) and material.node_tree is not None and len(material.node_tree.nodes) > 0:
        warnings.append("material '%s' does not use nodes but keeps an unused node tree; left as it is, so it "
                        "renders without the baked light" % material.name)
        return False
    return True


def _show_light_in_materials(transaction, objects, textured: Set[str], warnings: List[str]) -> None:
    for obj in objects:
        if obj.data.library is None:  # a linked mesh's slots are the library's
            _fill_slots(transaction, obj)
    used = dict.fromkeys(slot.material for obj in objects for slot in obj.material_slots)  # in order, once each
    materials = [material for material in used if material is not None and _editable(material, warnings)]
    if not materials:
        return
    group = _light_group(transaction)
    for material in materials:
        if not uses_nodes(material):
            _enable_nodes(transaction, material)
        _insert_light(transaction, material, group, material.name in textured)


# --- Transaction ---------------------------------------------------------------------------------

class _Transaction:
    """Records every change so a failure can put the file back exactly as it was."""

    def __init__(self):
        self.set_aside = []        # (mesh, temporary name, original name)
        self.added = []            # (mesh, attribute name)
        self.active_colors = []    # (mesh, active color name or None, render color index)
        self.modifiers = []        # (object, modifier name, previous settings or None when added)
        self.created_groups = []   # (node group, the name it is to have)
        self.inserted = []         # (material, name of the light group node)
        self.retargeted = []       # (material, light group node name, its previous node group)
        self.enabled_nodes = []    # materials whose nodes the bake switched on
        self.created_materials = []
        self.filled_slots = []     # (object, slot index)
        self.added_slots = []      # objects given their only slot
        self.created_carriers = []
        self.replaced_carriers = []  # carriers of an earlier bake, removed on commit

    def rollback(self) -> None:
        for material, name, previous in reversed(self.retargeted):
            material.node_tree.nodes[name].node_tree = previous
        for material, name in reversed(self.inserted):
            _take_out_light(material, material.node_tree.nodes[name])
        for material in reversed(self.enabled_nodes):
            _disable_nodes(material)
        for obj, index in reversed(self.filled_slots):
            obj.material_slots[index].material = None
        for obj in reversed(self.added_slots):
            _remove_added_slot(obj)
        for material in self.created_materials:
            bpy.data.materials.remove(material)
        for obj, name, previous in reversed(self.modifiers):
            modifier = obj.modifiers.get(name)
            if modifier is None:
                continue
            if previous is None:
                obj.modifiers.remove(modifier)
            else:
                _move_modifier(obj, name, previous["index"])
                modifier.node_group = previous["group"]
                for key, value in previous["values"].items():
                    modifier[key] = value
        for carrier in self.created_carriers:
            carriers.remove(carrier)
        for group, _name in self.created_groups:
            bpy.data.node_groups.remove(group)
        for mesh, name in reversed(self.added):
            attribute = mesh.attributes.get(name)
            if attribute is not None:
                mesh.attributes.remove(attribute)
        for mesh, temporary, original in self.set_aside:
            mesh.attributes[temporary].name = original
        for mesh, active_name, render_index in self.active_colors:
            _set_active_color(mesh, active_name, render_index)

    def commit(self) -> None:
        for mesh, temporary, _original in self.set_aside:
            mesh.attributes.remove(mesh.attributes[temporary])
        for carrier in self.replaced_carriers:
            carriers.remove(carrier)
        for carrier in self.created_carriers:
            carriers.take_name(carrier)
        for group, name in self.created_groups:  # an outdated group nothing uses any more gives way
            outdated = bpy.data.node_groups.get(name)
            if outdated is not None and outdated != group and outdated.users == 0:
                bpy.data.node_groups.remove(outdated)
                group.name = name


def _set_active_color(mesh, name, render_index) -> None:
    colors = mesh.color_attributes
    if name is not None and name in colors:
        colors.active_color = colors[name]
    if render_index is not None and 0 <= render_index < len(colors):
        colors.render_color_index = render_index


def _rgba(radiance: np.ndarray) -> np.ndarray:
    rgba = np.ones(radiance.shape[:2] + (4,), dtype=np.float32)
    rgba[..., :3] = radiance
    return rgba


def _per_frame(frames: List[int], layers: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
    """Each layer's per-frame attributes: name -> (corners, 4) RGBA."""
    per_frame = {}
    for layer, values in layers.items():
        per_frame.update(zip([frame_attribute(layer, f) for f in frames], _rgba(values)))
    return per_frame


class _Stored(NamedTuple):
    """Where one object's bake is, for its display modifier."""
    carrier: Optional[bpy.types.Object] = None   # the evaluated surface's (carriers.py)
    elements: Optional[bpy.types.Object] = None  # compact storage's carriers
    frames: Optional[bpy.types.Object] = None
    frame_points: int = 0  # the points of a frame's run on the frames' carrier
    image_counts: Optional[Dict[str, int]] = None  # per display layer, in compact storage


def _compact(transaction: _Transaction, obj, frames: List[int], layers: Dict[str, np.ndarray], corner_vertex,
             bound: float, warnings: List[str]):
    """Compact storage of the layers (compact_storage.py) in two new carriers: the elements' images
    and slots, and a run of points a frame holding the images' weights then the kept elements'
    values. Returns (each corner's element as int32, _Stored without the surface's carrier), or None
    where it would not store at most half of every frame as it is (a still, or light that changes
    everywhere: the exact form then costs little more), or with a warning where the frames' points
    would pass what the display's float index reaches exactly."""
    elements = compact_storage.elements(list(layers.values()), corner_vertex)
    count = len(elements.corners)
    stored = {layer: compact_storage.compress(values[:, elements.first_corner, :], elements.corners, bound)
              for layer, values in layers.items()}
    run = max([1] + [c.images.shape[0] + len(c.kept) for c in stored.values()])
    if _compact_bytes(stored, count, len(elements.of_corner), run, len(frames)) * _LEAST_SAVING >= \
            _PER_FRAME_BYTES * len(frames) * len(elements.of_corner) * len(layers):
        return None
    if run * len(frames) >= _EXACT_FLOAT_INDEX:
        warnings.append("object '%s': compact storage would need %d values for its %d frames, more than the "
                        "display indexes exactly (%d); its light is stored every frame as it is (a larger "
                        "Storage Error keeps fewer values)" % (obj.name, run * len(frames), len(frames),
                                                               _EXACT_FLOAT_INDEX))
        return None
    element_attributes, frame_attributes = {}, {}
    for layer, c in stored.items():
        images = c.images.shape[0]
        element_attributes.update((image_attribute(layer, k), _rgba(c.images[k][None])[0]) for k in range(images))
        slots = np.full(count, -1, dtype=np.int32)
        slots[c.kept] = images + np.arange(len(c.kept), dtype=np.int32)
        element_attributes[slot_attribute(layer)] = slots
        values = np.zeros((len(frames), run, 3), dtype=np.float32)
        values[:, :images] = c.weights[:, :, None]
        values[:, images:images + len(c.kept)] = c.kept_values
        frame_attributes[frames_attribute(layer)] = _rgba(values.reshape(1, -1, 3))[0]
    made = _Stored(elements=carriers.new_points(obj, ELEMENTS_SUFFIX, count, element_attributes))
    transaction.created_carriers.append(made.elements)
    made = made._replace(frames=carriers.new_points(obj, FRAMES_SUFFIX, run * len(frames), frame_attributes),
                         frame_points=run, image_counts={layer: c.images.shape[0] for layer, c in stored.items()})
    transaction.created_carriers.append(made.frames)
    return elements.of_corner.astype(np.int32), made


def _compact_bytes(stored, count: int, corners: int, run: int, frames: int) -> int:
    """What compact storage adds to the file: each corner's element, the elements' points with the
    layers' images and slots, and the frames' points with the layers' runs."""
    images = sum(c.images.shape[0] for c in stored.values())
    return (2 * _CARRIER_BYTES + _INDEX_BYTES * corners
            + count * (_POINT_BYTES + _PER_FRAME_BYTES * images + _INDEX_BYTES * len(stored))
            + run * frames * (_POINT_BYTES + _PER_FRAME_BYTES * len(stored)))


def _write_mesh(transaction: _Transaction, obj, frames: List[int], layers: Dict[str, np.ndarray], shown_frame: int,
                surface: Optional[EvaluatedSurface], written: Set[str], storage_bound: float,
                warnings: List[str]) -> _Stored:
    """Writes each display layer's light (layers: layer name -> (frames, corners, 3)): per frame, or
    with storage_bound > 0 in compact storage within that bound. Where the object's modifiers give
    it other corners than its mesh, or its mesh is shared (the mesh then holds only the display
    attributes, written once: written holds the meshes done) or linked from a library (it then
    holds nothing), a carrier of the evaluated surface holds what is per corner."""
    mesh = obj.data
    compact = None
    if storage_bound > 0:
        if surface is not None:
            corner_vertex = surface.corner_vertices
        else:
            corner_vertex = np.empty(len(mesh.loops), dtype=np.int64)
            mesh.loops.foreach_get("vertex_index", corner_vertex)
        compact = _compact(transaction, obj, frames, layers, corner_vertex, storage_bound, warnings)
    if compact is not None:
        per_corner, stored = {ELEMENT_ATTRIBUTE: compact[0]}, compact[1]
    else:  # every frame as it is (also where compact storage gives way)
        per_corner, stored = _per_frame(frames, layers), _Stored()
    if mesh.name_full in written or mesh.library is not None:  # a linked mesh cannot take attributes
        stored = stored._replace(carrier=carriers.new_carrier(obj, surface, per_corner))
        transaction.created_carriers.append(stored.carrier)
        return stored
    written.add(mesh.name_full)
    colors = mesh.color_attributes
    active = colors.active_color.name if colors.active_color is not None else None
    transaction.active_colors.append((mesh, active, colors.render_color_index))
    for name in [a.name for a in mesh.attributes if _is_ours(a.name)]:
        temporary = _SET_ASIDE_PREFIX + name
        mesh.attributes[name].name = temporary
        transaction.set_aside.append((mesh, temporary, name))
    if surface is not None:
        stored = stored._replace(carrier=carriers.new_carrier(obj, surface, per_corner))
        transaction.created_carriers.append(stored.carrier)
        # The display modifier gives the evaluated corners their values; the mesh's own corners
        # have none (black where the modifier is switched off).
        shown_values = np.zeros((len(mesh.loops), 4), dtype=np.float32)
        displayed = {layer: shown_values for layer in layers}
    else:
        shown = frames.index(shown_frame)
        displayed = dict(per_corner)
        displayed.update((layer, _rgba(values[shown][None])[0]) for layer, values in layers.items())
    for name, value in displayed.items():
        data_type, field = ('INT', "value") if value.dtype == np.int32 else ('FLOAT_COLOR', "color")
        attribute = mesh.attributes.new(name, data_type, 'CORNER')
        transaction.added.append((mesh, attribute.name))
        if attribute.name != name:
            raise BakeError("mesh '%s': cannot create attribute '%s'" % (mesh.name, name))
        attribute.data.foreach_set(field, value.ravel())
        if after_attribute_written is not None:
            after_attribute_written(mesh.name, name)
    # The display attribute is the one the viewport's attribute shading and renders show.
    _set_active_color(mesh, DISPLAY_ATTRIBUTE, list(colors.keys()).index(DISPLAY_ATTRIBUTE))
    return stored


def _move_modifier(obj, name: str, index: int) -> None:
    """Moves a modifier to index in the stack (ObjectModifiers.move came in 3.5)."""
    modifiers = obj.modifiers
    current = modifiers.find(name)
    if current == index:
        return
    if hasattr(modifiers, "move"):
        modifiers.move(current, index)
    else:
        with bpy.context.temp_override(object=obj):
            bpy.ops.object.modifier_move_to_index(modifier=name, index=index)


def _attach_display(transaction: _Transaction, obj, group, frames: List[int], layers, stored: _Stored) -> None:
    modifier = obj.modifiers.get(DISPLAY_MODIFIER_NAME)
    if modifier is not None and modifier.type != 'NODES':
        raise BakeError("object '%s': a modifier named '%s' exists and is not ours; rename it"
                        % (obj.name, DISPLAY_MODIFIER_NAME))
    inputs = {name: group_input_identifier(group, name)
              for name in ("First Frame", "Last Frame", "Two Sided", "Carrier", "Incoming Light", "Elements", "Frames",
                           "Frame Points", *IMAGE_COUNT_INPUTS.values())}
    if modifier is None:
        modifier = obj.modifiers.new(DISPLAY_MODIFIER_NAME, 'NODES')
        transaction.modifiers.append((obj, modifier.name, None))
    else:
        previous = {"group": modifier.node_group,
                    "values": {k: modifier[k] for k in inputs.values() if k in modifier.keys()},
                    "index": obj.modifiers.find(modifier.name)}
        transaction.modifiers.append((obj, modifier.name, previous))
        transaction.replaced_carriers += carriers.carriers_in(modifier)
        # Last, after any modifier added since the last bake: the bake is of the whole stack, and a
        # carrier is read by the corners the stack ends with.
        _move_modifier(obj, modifier.name, len(obj.modifiers) - 1)
    modifier.node_group = group
    modifier[inputs["First Frame"]] = int(frames[0])
    modifier[inputs["Last Frame"]] = int(frames[-1])
    modifier[inputs["Two Sided"]] = BACK_DISPLAY_ATTRIBUTE in layers
    modifier[inputs["Carrier"]] = stored.carrier
    modifier[inputs["Incoming Light"]] = LIGHT_ATTRIBUTE in layers
    modifier[inputs["Elements"]] = stored.elements
    modifier[inputs["Frames"]] = stored.frames
    modifier[inputs["Frame Points"]] = stored.frame_points
    for layer, name in IMAGE_COUNT_INPUTS.items():
        modifier[inputs[name]] = int((stored.image_counts or {}).get(layer, 0))
    obj.update_tag()


def write_results(scene, frames: List[int], results: Dict[str, Dict[str, np.ndarray]],
                  surfaces: Optional[Dict[str, EvaluatedSurface]] = None,
                  textured: Optional[Set[str]] = None, storage_bound: float = 0.0) -> List[str]:
    """results maps object name -> display layer (display_names.DISPLAY_LAYERS: "radiosity" always;
    the back of an open surface; the incoming light of an image-textured mesh) -> (F, C, 3) values;
    surfaces the evaluated surfaces whose corners (C) they are of, where they are not the mesh's;
    textured the materials whose texture the display multiplies by the incoming light; storage_bound
    0 for every frame's light as it is, else compact storage within that bound (compact_storage.py).
    All-or-nothing; returns warnings."""
    surfaces = surfaces or {}
    targets = []
    for name, layers in results.items():
        obj = scene.objects.get(name)
        if obj is None or obj.type != 'MESH':
            raise BakeError("object '%s' disappeared or changed type during the bake" % name)
        if obj.mode == 'EDIT':
            raise BakeError("object '%s' is in Edit Mode; leave it and bake again" % name)
        corners = len(surfaces[name].corner_vertices) if name in surfaces else len(obj.data.loops)
        if corners != layers[DISPLAY_ATTRIBUTE].shape[1]:
            raise BakeError("object '%s' changed during the bake (%d face corners, %d baked)"
                            % (name, corners, layers[DISPLAY_ATTRIBUTE].shape[1]))
        targets.append((obj, layers))
    shown_frame = min(max(scene.frame_current, frames[0]), frames[-1])
    transaction = _Transaction()
    warnings = []
    try:
        _show_light_in_materials(transaction, [obj for obj, _layers in targets], textured or set(), warnings)
        written = set()
        carried = {obj.name: _write_mesh(transaction, obj, frames, layers, shown_frame, surfaces.get(obj.name),
                                         written, storage_bound, warnings)
                   for obj, layers in targets}
        group = _display_group(transaction)
        for obj, layers in targets:
            _attach_display(transaction, obj, group, frames, layers, carried[obj.name])
    except BaseException:
        transaction.rollback()
        raise
    transaction.commit()
    for obj, _layers in targets:
        obj.data.update()
    return warnings


# --- Removal -------------------------------------------------------------------------------------

def is_baked(obj) -> bool:
    """Whether the object holds a bake (cheap: panels poll it on every redraw): its display modifier
    and the display attribute (a linked duplicate's mesh keeps it for another object's bake), or, for
    a mesh linked from a library, which holds nothing, the modifier's carrier."""
    if obj.type != 'MESH':
        return False
    modifier = obj.modifiers.get(DISPLAY_MODIFIER_NAME)
    if modifier is None:
        return False
    if obj.data.library is not None:
        return modifier.type == 'NODES' and carriers.carrier_in(modifier) is not None
    return obj.data.attributes.get(DISPLAY_ATTRIBUTE) is not None


def file_has_bake() -> bool:
    return any(is_baked(obj) for obj in bpy.data.objects)


def remove_bake(objects) -> int:
    """Removes the bake from the objects: their radiosity attributes, display modifier, the material
    made for them, and the light group from their materials that no other baked object uses (each
    material's links as they were). What no longer has users goes too. Returns how many objects
    had a bake."""
    objects = [obj for obj in objects if is_baked(obj)]
    for obj in objects:
        modifier = obj.modifiers.get(DISPLAY_MODIFIER_NAME)
        if modifier is not None and modifier.type == 'NODES':
            held = carriers.carriers_in(modifier)
            obj.modifiers.remove(modifier)
            for carrier in held:
                carriers.remove(carrier)
    for mesh in {obj.data for obj in objects if obj.data.library is None}:  # a linked mesh holds nothing
        if any(user.data == mesh and user.modifiers.get(DISPLAY_MODIFIER_NAME) is not None
               for user in bpy.data.objects):
            continue  # a linked duplicate keeps its bake: the mesh's display attributes are its too
        for name in [a.name for a in mesh.attributes if _is_ours(a.name)]:
            mesh.attributes.remove(mesh.attributes[name])
        for obj in objects:
            if obj.data == mesh:
                _unfill_slots(obj)
    still_baked = {slot.material for obj in bpy.data.objects if is_baked(obj) for slot in obj.material_slots}
    materials = {slot.material for obj in objects for slot in obj.material_slots} - still_baked - {None}
    for material in materials:
        if material.library is not None:
            continue
        for node in _light_nodes(material):
            _take_out_light(material, node)
        if material.get(_NODES_MARKER):
            _disable_nodes(material)
    for material in [m for m in bpy.data.materials if m.get(_CREATED_MARKER) and m.users == 0]:
        bpy.data.materials.remove(material)
    for name, marker in ((DISPLAY_GROUP_NAME, DISPLAY_GROUP_MARKER), (LIGHT_GROUP_NAME, LIGHT_GROUP_MARKER)):
        group = bpy.data.node_groups.get(name)
        if group is not None and group.get(marker) is not None and group.users == 0:
            bpy.data.node_groups.remove(group)
    return len(objects)


# --- Material override ---------------------------------------------------------------------------

def display_material():
    """The override material: the baked light alone, as emission of strength 1."""
    material = bpy.data.materials.get(DISPLAY_MATERIAL_NAME)
    if material is not None:
        return material
    material = bpy.data.materials.new(DISPLAY_MATERIAL_NAME)
    set_uses_nodes(material, True)
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    output = nodes.new('ShaderNodeOutputMaterial')
    output.location = (250, 0)
    links.new(_baked_emission(nodes, links, 0), output.inputs["Surface"])
    return material
