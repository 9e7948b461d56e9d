"""Writes bake results into the .blend (touches bpy), transactionally.

Per baked mesh object: one FLOAT_COLOR CORNER attribute per frame, radiosity_NNNN, plus a
"radiosity" attribute that a Geometry Nodes modifier ("Radiosity Display") overwrites with the
current frame's values at evaluation time, so playback and renders follow the frame without the
add-on installed. If anything fails midway every change is undone.
"""
from typing import Dict, List, Optional

import bpy
import numpy as np

from .display_names import (ATTRIBUTE_PREFIX, BACK_ATTRIBUTE_PREFIX, BACK_DISPLAY_ATTRIBUTE, DISPLAY_ATTRIBUTE,
                            DISPLAY_GROUP_NAME, DISPLAY_MATERIAL_NAME, DISPLAY_MODIFIER_NAME, FRAME_DIGITS,
                            attribute_name, back_attribute_name, is_bake_attribute)
from .scene_data import BakeError

_GROUP_MARKER = "animrad_display_version"  # identifies our node group; bump when its graph changes
_GROUP_VERSION = 2  # 2: the back of open surfaces
_SET_ASIDE_PREFIX = ".radiosity_previous_"

# Fault injection for tests/blender/test_faults.py: when set, called as hook(mesh name, attribute
# name) after every attribute is written, so a test can fail the write midway and check the rollback.
after_attribute_written = None


# --- Geometry Nodes display ----------------------------------------------------------------------

def _new_group_socket(group, in_out: str, socket_type: str, name: str):
    if hasattr(group, "interface"):  # Blender 4.0+
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    return (group.inputs if in_out == 'INPUT' else group.outputs).new(socket_type, name)


def _group_input_identifier(group, name: str) -> str:
    if hasattr(group, "interface"):
        return next(item.identifier for item in group.interface.items_tree
                    if getattr(item, "in_out", None) == 'INPUT' and item.name == name)
    return group.inputs[name].identifier


def _enabled(sockets, name: str, socket_type: str):
    """The socket of that name and type that the node's data type enables (3.x keeps one per type)."""
    return next(s for s in sockets if s.name == name and s.type == socket_type and s.enabled)


def _build_display_group():
    """Scene Time frame -> clamp to the baked range -> "radiosity_NNNN" -> Named Attribute -> Store
    Named Attribute "radiosity" (corner color); with "Two Sided" on, the same again for
    "radiosity_back_NNNN" -> "radiosity_back"."""
    group = bpy.data.node_groups.new(DISPLAY_GROUP_NAME, 'GeometryNodeTree')
    group[_GROUP_MARKER] = _GROUP_VERSION
    if hasattr(group, "is_modifier"):
        group.is_modifier = True
    _new_group_socket(group, 'INPUT', 'NodeSocketGeometry', "Geometry")
    _new_group_socket(group, 'INPUT', 'NodeSocketInt', "First Frame")
    _new_group_socket(group, 'INPUT', 'NodeSocketInt', "Last Frame")
    _new_group_socket(group, 'INPUT', 'NodeSocketBool', "Two Sided")
    _new_group_socket(group, 'OUTPUT', 'NodeSocketGeometry', "Geometry")
    nodes, links = group.nodes, group.links

    def node(kind, x, y=0, **settings):
        new = nodes.new(kind)
        new.location = (x, y)
        for key, value in settings.items():
            setattr(new, key, value)
        return new

    group_in = node('NodeGroupInput', -1400)
    time = node('GeometryNodeInputSceneTime', -1400, -200)
    clamp = node('ShaderNodeClamp', -1200)
    floor = node('ShaderNodeMath', -1000, operation='FLOOR')  # subframes (motion blur) use their frame
    offset = node('ShaderNodeMath', -800, operation='ADD')
    to_string = node('FunctionNodeValueToString', -600)
    digits = node('FunctionNodeSliceString', -400)
    links.new(time.outputs["Frame"], clamp.inputs["Value"])
    links.new(group_in.outputs["First Frame"], clamp.inputs["Min"])
    links.new(group_in.outputs["Last Frame"], clamp.inputs["Max"])
    links.new(clamp.outputs[0], floor.inputs[0])
    links.new(floor.outputs[0], offset.inputs[0])
    offset.inputs[1].default_value = 10.0 ** FRAME_DIGITS  # 10000 + frame -> "1NNNN": the digits with zeros
    links.new(offset.outputs[0], to_string.inputs["Value"])
    to_string.inputs["Decimals"].default_value = 0
    links.new(to_string.outputs["String"], digits.inputs["String"])
    digits.inputs["Position"].default_value = 1
    digits.inputs["Length"].default_value = FRAME_DIGITS

    def store(geometry_socket, prefix, display_name, y):
        """prefix + the frame's digits -> Named Attribute -> Store Named Attribute display_name."""
        name = node('FunctionNodeReplaceString', -200, y)  # not Join Strings: its input order varies by version
        named = node('GeometryNodeInputNamedAttribute', 0, y, data_type='FLOAT_COLOR')
        stored = node('GeometryNodeStoreNamedAttribute', 200, y, data_type='FLOAT_COLOR', domain='CORNER')
        name.inputs["String"].default_value = prefix + "#" * FRAME_DIGITS
        name.inputs["Find"].default_value = "#" * FRAME_DIGITS
        links.new(digits.outputs["String"], name.inputs["Replace"])
        links.new(name.outputs["String"], named.inputs["Name"])
        links.new(geometry_socket, stored.inputs["Geometry"])
        stored.inputs["Name"].default_value = display_name
        links.new(_enabled(named.outputs, "Attribute", 'RGBA'), _enabled(stored.inputs, "Value", 'RGBA'))
        return stored

    front = store(group_in.outputs["Geometry"], ATTRIBUTE_PREFIX, DISPLAY_ATTRIBUTE, 0)
    back = store(front.outputs["Geometry"], BACK_ATTRIBUTE_PREFIX, BACK_DISPLAY_ATTRIBUTE, -300)
    sides = node('GeometryNodeSwitch', 400, input_type='GEOMETRY')  # one-sided objects store no back
    links.new(group_in.outputs["Two Sided"], _enabled(sides.inputs, "Switch", 'BOOLEAN'))
    links.new(front.outputs["Geometry"], _enabled(sides.inputs, "False", 'GEOMETRY'))
    links.new(back.outputs["Geometry"], _enabled(sides.inputs, "True", 'GEOMETRY'))
    group_out = node('NodeGroupOutput', 600)
    links.new(_enabled(sides.outputs, "Output", 'GEOMETRY'), group_out.inputs["Geometry"])
    return group


def _display_group(transaction):
    existing = bpy.data.node_groups.get(DISPLAY_GROUP_NAME)
    if existing is not None and existing.get(_GROUP_MARKER) == _GROUP_VERSION and existing.library is None:
        return existing
    group = _build_display_group()
    transaction.created_groups.append(group)
    return group


# --- Transaction ---------------------------------------------------------------------------------

class _Transaction:
    """Records every change so a failure can put the file back exactly as it was."""

    def __init__(self):
        self.set_aside = []        # (mesh, temporary name, original name)
        self.added = []            # (mesh, attribute name)
        self.active_colors = []    # (mesh, active color name or None, render color index)
        self.modifiers = []        # (object, modifier name, previous settings or None when added)
        self.created_groups = []

    def rollback(self) -> None:
        for obj, name, previous in reversed(self.modifiers):
            modifier = obj.modifiers.get(name)
            if modifier is None:
                continue
            if previous is None:
                obj.modifiers.remove(modifier)
            else:
                modifier.node_group = previous["group"]
                for key, value in previous["values"].items():
                    modifier[key] = value
        for group in self.created_groups:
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
        for group in self.created_groups:  # an outdated group nothing uses any more gives way
            outdated = bpy.data.node_groups.get(DISPLAY_GROUP_NAME)
            if outdated is not None and outdated != group and outdated.users == 0:
                bpy.data.node_groups.remove(outdated)
                group.name = DISPLAY_GROUP_NAME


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


def _write_mesh(transaction: _Transaction, mesh, frames: List[int], radiance: np.ndarray,
                back: Optional[np.ndarray], shown_frame: int) -> None:
    colors = mesh.color_attributes
    active = colors.active_color.name if colors.active_color is not None else None
    transaction.active_colors.append((mesh, active, colors.render_color_index))
    for name in [a.name for a in mesh.attributes if is_bake_attribute(a.name)]:
        temporary = _SET_ASIDE_PREFIX + name
        mesh.attributes[name].name = temporary
        transaction.set_aside.append((mesh, temporary, name))
    shown = frames.index(shown_frame)
    rgba = _rgba(radiance)
    names = [attribute_name(f) for f in frames] + [DISPLAY_ATTRIBUTE]
    values = list(rgba) + [rgba[shown]]
    if back is not None:
        back_rgba = _rgba(back)
        names += [back_attribute_name(f) for f in frames] + [BACK_DISPLAY_ATTRIBUTE]
        values += list(back_rgba) + [back_rgba[shown]]
    for name, value in zip(names, values):
        attribute = mesh.attributes.new(name, 'FLOAT_COLOR', 'CORNER')
        transaction.added.append((mesh, attribute.name))
        if attribute.name != name:
            raise BakeError("mesh '%s': cannot create attribute '%s'" % (mesh.name, name))
        attribute.data.foreach_set("color", value.ravel())
        if after_attribute_written is not None:
            after_attribute_written(mesh.name, name)
    # The display attribute is the one the viewport's attribute shading and renders show.
    _set_active_color(mesh, DISPLAY_ATTRIBUTE, list(colors.keys()).index(DISPLAY_ATTRIBUTE))


def _attach_display(transaction: _Transaction, obj, group, frames: List[int], two_sided: bool) -> None:
    modifier = obj.modifiers.get(DISPLAY_MODIFIER_NAME)
    if modifier is not None and modifier.type != 'NODES':
        raise BakeError("object '%s': a modifier named '%s' exists and is not ours; rename it"
                        % (obj.name, DISPLAY_MODIFIER_NAME))
    first, last, sides = (_group_input_identifier(group, name) for name in ("First Frame", "Last Frame", "Two Sided"))
    if modifier is None:
        modifier = obj.modifiers.new(DISPLAY_MODIFIER_NAME, 'NODES')
        transaction.modifiers.append((obj, modifier.name, None))
    else:
        previous = {"group": modifier.node_group,
                    "values": {k: modifier[k] for k in (first, last, sides) if k in modifier.keys()}}
        transaction.modifiers.append((obj, modifier.name, previous))
    modifier.node_group = group
    modifier[first] = int(frames[0])
    modifier[last] = int(frames[-1])
    modifier[sides] = two_sided
    obj.update_tag()


def write_results(scene, frames: List[int], results: Dict[str, np.ndarray],
                  back_results: Optional[Dict[str, np.ndarray]] = None) -> None:
    """results maps object name -> (F, C, 3) radiance, back_results the same for the backs of open
    surfaces (a subset of the names). All-or-nothing."""
    back_results = back_results or {}
    targets = []
    for name, radiance in results.items():
        obj = scene.objects.get(name)
        if obj is None or obj.type != 'MESH':
            raise BakeError("object '%s' disappeared or changed type during the bake" % name)
        if obj.mode == 'EDIT':
            raise BakeError("object '%s' is in Edit Mode; leave it and bake again" % name)
        if len(obj.data.loops) != radiance.shape[1]:
            raise BakeError("object '%s' changed during the bake (%d face corners, %d baked)"
                            % (name, len(obj.data.loops), radiance.shape[1]))
        targets.append((obj, radiance))
    shown_frame = min(max(scene.frame_current, frames[0]), frames[-1])
    transaction = _Transaction()
    try:
        for obj, radiance in targets:
            _write_mesh(transaction, obj.data, frames, radiance, back_results.get(obj.name), shown_frame)
        group = _display_group(transaction)
        for obj, _radiance in targets:
            _attach_display(transaction, obj, group, frames, obj.name in back_results)
    except BaseException:
        transaction.rollback()
        raise
    transaction.commit()
    for obj, _radiance in targets:
        obj.data.update()


# --- Viewing -------------------------------------------------------------------------------------

def _display_material():
    material = bpy.data.materials.get(DISPLAY_MATERIAL_NAME)
    if material is not None:
        return material
    material = bpy.data.materials.new(DISPLAY_MATERIAL_NAME)
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    sides = nodes.new('ShaderNodeMixShader')  # the back of an open surface shows its own bake
    sides.location = (100, 0)
    for index, name in enumerate((DISPLAY_ATTRIBUTE, BACK_DISPLAY_ATTRIBUTE)):
        attribute = nodes.new('ShaderNodeAttribute')
        attribute.attribute_type = 'GEOMETRY'
        attribute.attribute_name = name
        emission = nodes.new('ShaderNodeEmission')
        emission.inputs["Strength"].default_value = 1.0
        attribute.location, emission.location = (-400, -200 * index), (-150, -200 * index)
        links.new(attribute.outputs["Color"], emission.inputs["Color"])
        links.new(emission.outputs["Emission"], sides.inputs[1 + index])
    geometry = nodes.new('ShaderNodeNewGeometry')
    geometry.location = (-150, 200)
    links.new(geometry.outputs["Backfacing"], sides.inputs["Fac"])
    output = nodes.new('ShaderNodeOutputMaterial')
    output.location = (350, 0)
    links.new(sides.outputs["Shader"], output.inputs["Surface"])
    return material


def setup_viewing(scene, view_layer) -> None:
    """Solid shading by attribute color in every 3D viewport and in Workbench renders; a material
    override rendering the bake as emission of strength 1; the Standard view transform so pixels
    show the baked radiance unchanged."""
    shadings = [scene.display.shading]
    for screen in bpy.data.screens:
        for area in screen.areas:
            shadings += [space.shading for space in area.spaces if space.type == 'VIEW_3D']
    for index, shading in enumerate(shadings):
        if index > 0:
            shading.type = 'SOLID'
        shading.light = 'FLAT'
        shading.color_type = 'VERTEX'
    view_layer.material_override = _display_material()
    scene.view_settings.view_transform = 'Standard'
    scene.view_settings.look = 'None'
