"""The Geometry Nodes display of a bake (touches bpy): the node group "Radiosity Display" that the
display modifier of every baked object runs, so the current frame's light is stored in the
`radiosity` attributes at evaluation time, in playback and renders, without the add-on. It reads
the light where the write-back (writeback.py) put it: per frame in radiosity_NNNN attributes, or in
compact storage (compact_storage.py) through the elements' and frames' carriers."""
import bpy

from .compact_storage import MAX_IMAGES
from .display_names import (BACK_DISPLAY_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE, BAKED_FLAG_ATTRIBUTE, DISPLAY_ATTRIBUTE,
                            DISPLAY_GROUP_NAME, FRAME_DIGITS, LIGHT_ATTRIBUTE, TEXTURED_FLAG_ATTRIBUTE, frame_prefix)
from .storage_names import ELEMENT_ATTRIBUTE, frames_attribute, image_attribute, slot_attribute

DISPLAY_GROUP_MARKER = "animrad_display_version"  # identifies our node group; bump when its graph changes
# 2: the baked flag; 3: the back of open surfaces; 4: carriers; 5: incoming light; 6: compact storage
DISPLAY_GROUP_VERSION = 6
# The group input that gives each display layer's image count in compact storage.
# Stored on the display's own copies of the carriers (never in the file): see owned().
OWNED_COPY_ATTRIBUTE = "radiosity_owned"
IMAGE_COUNT_INPUTS = {DISPLAY_ATTRIBUTE: "Images", BACK_DISPLAY_ATTRIBUTE: "Back Images",
                      LIGHT_ATTRIBUTE: "Light Images", BACK_LIGHT_ATTRIBUTE: "Light Back Images"}


def new_group_socket(group, in_out: str, socket_type: str, name: str):
    if hasattr(group, "interface"):  # Blender 4.0+
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    return (group.inputs if in_out == 'INPUT' else group.outputs).new(socket_type, name)


def group_input_identifier(group, name: str) -> str:
    if hasattr(group, "interface"):
        return next(item.identifier for item in group.interface.items_tree
                    if getattr(item, "in_out", None) == 'INPUT' and item.name == name)
    return group.inputs[name].identifier


def _enabled(sockets, name: str, socket_type: str):
    """The socket of that name and type that the node's data type enables (3.x keeps one per type)."""
    return next(s for s in sockets if s.name == name and s.type == socket_type and s.enabled)


def node_maker(nodes):
    """node(kind, x, y=0, **settings): a new node of the tree at (x, y) with those attributes set."""
    def node(kind, x, y=0, **settings):
        new = nodes.new(kind)
        new.location = (x, y)
        for key, value in settings.items():
            setattr(new, key, value)
        return new
    return node


def build_display_group():
    """Scene Time frame -> clamp to the baked range -> "radiosity_NNNN" -> Named Attribute (of the
    Carrier's mesh when there is one: by corner index where the object has the carrier's corners,
    else at the nearest surface point) -> Store Named Attribute "radiosity" (corner color); with "Two
    Sided" on, the same again for "radiosity_back_NNNN" -> "radiosity_back"; with "Incoming Light" on,
    the same for "radiosity_light_NNNN" (and its back); and on the points "radiosity_baked" = 1 and
    "radiosity_textured" = Incoming Light. In compact storage (the Elements carrier has points) each
    corner's value is instead its element's (radiosity_element), read from the carriers (compact_value)."""
    group = bpy.data.node_groups.new(DISPLAY_GROUP_NAME, 'GeometryNodeTree')
    group[DISPLAY_GROUP_MARKER] = DISPLAY_GROUP_VERSION
    if hasattr(group, "is_modifier"):
        group.is_modifier = True
    new_group_socket(group, 'INPUT', 'NodeSocketGeometry', "Geometry")
    new_group_socket(group, 'INPUT', 'NodeSocketInt', "First Frame")
    new_group_socket(group, 'INPUT', 'NodeSocketInt', "Last Frame")
    new_group_socket(group, 'INPUT', 'NodeSocketBool', "Two Sided")
    new_group_socket(group, 'INPUT', 'NodeSocketObject', "Carrier")
    new_group_socket(group, 'INPUT', 'NodeSocketBool', "Incoming Light")
    new_group_socket(group, 'INPUT', 'NodeSocketObject', "Elements")
    new_group_socket(group, 'INPUT', 'NodeSocketObject', "Frames")
    new_group_socket(group, 'INPUT', 'NodeSocketInt', "Frame Points")
    for name in IMAGE_COUNT_INPUTS.values():
        new_group_socket(group, 'INPUT', 'NodeSocketInt', name)
    new_group_socket(group, 'OUTPUT', 'NodeSocketGeometry', "Geometry")
    nodes, links = group.nodes, group.links

    node = node_maker(nodes)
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

    # Where the values are: the object's own corners (no carrier: 0 corners), the carrier's by index
    # (the same corner count), or the carrier's nearest surface point (other corners).
    carrier = node('GeometryNodeObjectInfo', -1400, -500)
    links.new(group_in.outputs["Carrier"], carrier.inputs["Object"])
    carrier_size = node('GeometryNodeAttributeDomainSize', -1200, -500)
    own_size = node('GeometryNodeAttributeDomainSize', -1200, -700)
    links.new(carrier.outputs["Geometry"], carrier_size.inputs["Geometry"])
    links.new(group_in.outputs["Geometry"], own_size.inputs["Geometry"])
    apart = node('FunctionNodeCompare', -1000, -500, data_type='INT', operation='GREATER_THAN')
    links.new(carrier_size.outputs["Face Corner Count"], _enabled(apart.inputs, "A", 'INT'))
    _enabled(apart.inputs, "B", 'INT').default_value = 0
    same_corners = node('FunctionNodeCompare', -1000, -700, data_type='INT', operation='EQUAL')
    links.new(carrier_size.outputs["Face Corner Count"], _enabled(same_corners.inputs, "A", 'INT'))
    links.new(own_size.outputs["Face Corner Count"], _enabled(same_corners.inputs, "B", 'INT'))
    corner_index = node('GeometryNodeInputIndex', -1000, -900)

    def switch(condition, if_false, if_true, x, y):
        chosen = node('GeometryNodeSwitch', x, y, input_type='RGBA')
        links.new(condition, _enabled(chosen.inputs, "Switch", 'BOOLEAN'))
        links.new(if_false, _enabled(chosen.inputs, "False", 'RGBA'))
        links.new(if_true, _enabled(chosen.inputs, "True", 'RGBA'))
        return _enabled(chosen.outputs, "Output", 'RGBA')

    # Compact storage: the elements' carrier has points (else per-frame attributes).
    elements = node('GeometryNodeObjectInfo', -1400, -1100)
    frames = node('GeometryNodeObjectInfo', -1400, -1300)
    links.new(group_in.outputs["Elements"], elements.inputs["Object"])
    links.new(group_in.outputs["Frames"], frames.inputs["Object"])
    elements_size = node('GeometryNodeAttributeDomainSize', -1200, -1100)
    links.new(elements.outputs["Geometry"], elements_size.inputs["Geometry"])
    compact = node('FunctionNodeCompare', -1000, -1100, data_type='INT', operation='GREATER_THAN')
    links.new(elements_size.outputs["Point Count"], _enabled(compact.inputs, "A", 'INT'))
    _enabled(compact.inputs, "B", 'INT').default_value = 0
    element_of_corner = node('GeometryNodeInputNamedAttribute', -1000, -1300, data_type='INT')
    element_of_corner.inputs["Name"].default_value = ELEMENT_ATTRIBUTE

    def owned(geometry_socket, y):
        """The carrier's geometry copied once: a sampler of a geometry it does not own copies it
        (Blender 3.4), which for every image of every layer would cost a copy each frame."""
        copy = node('GeometryNodeStoreNamedAttribute', -1200, y, data_type='FLOAT', domain='POINT')
        links.new(geometry_socket, copy.inputs["Geometry"])
        copy.inputs["Name"].default_value = OWNED_COPY_ATTRIBUTE
        return copy.outputs["Geometry"]

    element_points, frame_points = owned(elements.outputs["Geometry"], -1500), owned(frames.outputs["Geometry"], -1700)
    # The frame's run of points on the frames' carrier starts at (frame - first) x points a frame.
    into_range = node('ShaderNodeMath', -800, -1500, operation='SUBTRACT')
    links.new(floor.outputs[0], into_range.inputs[0])
    links.new(group_in.outputs["First Frame"], into_range.inputs[1])
    run_start = node('ShaderNodeMath', -600, -1500, operation='MULTIPLY')
    links.new(into_range.outputs[0], run_start.inputs[0])
    links.new(group_in.outputs["Frame Points"], run_start.inputs[1])

    def at_run(offset, x, y):
        """The index of a point of the frame's run: its start plus offset (a number or an int field)."""
        index = node('ShaderNodeMath', x, y, operation='ADD')
        links.new(run_start.outputs[0], index.inputs[0])
        if isinstance(offset, int):
            index.inputs[1].default_value = offset
        else:
            links.new(offset, index.inputs[1])
        return index.outputs[0]

    def sample(geometry_socket, value, index, x, y):
        sampled = node('GeometryNodeSampleIndex', x, y, data_type='FLOAT_COLOR', domain='POINT')
        links.new(geometry_socket, sampled.inputs["Geometry"])
        links.new(value, _enabled(sampled.inputs, "Value", 'RGBA'))
        links.new(index, sampled.inputs["Index"])
        return _enabled(sampled.outputs, "Value", 'RGBA')

    def compact_value(layer, y):
        """The layer at each corner from compact storage: its element's kept value in this frame's
        run on the frames' carrier, else the sum of its images times their weights, which lead the
        run. Images past the layer's count are not summed (the switches)."""
        named = node('GeometryNodeInputNamedAttribute', -3200, y, data_type='FLOAT_COLOR')
        named.inputs["Name"].default_value = frames_attribute(layer)
        run = _enabled(named.outputs, "Attribute", 'RGBA')
        total = node('ShaderNodeCombineXYZ', -3000, y).outputs[0]  # zero
        for k in range(MAX_IMAGES):
            x = -3000 + 200 * (k + 1)
            weight = sample(frame_points, run, at_run(k, x, y - 200), x, y - 300)
            image = node('GeometryNodeInputNamedAttribute', x, y - 500, data_type='FLOAT_COLOR')
            image.inputs["Name"].default_value = image_attribute(layer, k)
            term = node('ShaderNodeVectorMath', x, y - 700, operation='MULTIPLY_ADD')
            links.new(_enabled(image.outputs, "Attribute", 'RGBA'), term.inputs[0])
            links.new(weight, term.inputs[1])
            links.new(total, term.inputs[2])
            summed = node('FunctionNodeCompare', x, y - 900, data_type='INT', operation='GREATER_THAN')
            links.new(group_in.outputs[IMAGE_COUNT_INPUTS[layer]], _enabled(summed.inputs, "A", 'INT'))
            _enabled(summed.inputs, "B", 'INT').default_value = k
            chosen = node('GeometryNodeSwitch', x, y - 1100, input_type='VECTOR')
            links.new(summed.outputs["Result"], _enabled(chosen.inputs, "Switch", 'BOOLEAN'))
            links.new(total, _enabled(chosen.inputs, "False", 'VECTOR'))
            links.new(term.outputs[0], _enabled(chosen.inputs, "True", 'VECTOR'))
            total = _enabled(chosen.outputs, "Output", 'VECTOR')
        slot = node('GeometryNodeInputNamedAttribute', -1000, y - 300, data_type='INT')
        slot.inputs["Name"].default_value = slot_attribute(layer)
        slot_value = _enabled(slot.outputs, "Attribute", 'INT')
        kept = sample(frame_points, run, at_run(slot_value, -1000, y - 500), -800, y - 300)
        is_kept = node('FunctionNodeCompare', -800, y - 500, data_type='INT', operation='GREATER_EQUAL')
        links.new(slot_value, _enabled(is_kept.inputs, "A", 'INT'))
        _enabled(is_kept.inputs, "B", 'INT').default_value = 0
        element_value = switch(is_kept.outputs["Result"], total, kept, -600, y - 300)
        return sample(element_points, element_value, _enabled(element_of_corner.outputs, "Attribute", 'INT'),
                      -400, y - 300)

    def store(geometry_socket, layer, y):
        """The layer's frame attribute (layer_NNNN) -> Named Attribute (own or the carrier's), or
        the layer from compact storage -> Store Named Attribute layer; returns its geometry output."""
        name = node('FunctionNodeReplaceString', -600, y - 100)  # not Join Strings: its input order varies by version
        named = node('GeometryNodeInputNamedAttribute', -400, y - 100, data_type='FLOAT_COLOR')
        by_index = node('GeometryNodeSampleIndex', -200, y, data_type='FLOAT_COLOR', domain='CORNER')
        nearest = node('GeometryNodeSampleNearestSurface', -200, y - 250, data_type='FLOAT_COLOR')
        stored = node('GeometryNodeStoreNamedAttribute', 200, y, data_type='FLOAT_COLOR', domain='CORNER')
        name.inputs["String"].default_value = frame_prefix(layer) + "#" * FRAME_DIGITS
        name.inputs["Find"].default_value = "#" * FRAME_DIGITS
        links.new(digits.outputs["String"], name.inputs["Replace"])
        links.new(name.outputs["String"], named.inputs["Name"])
        per_frame = _enabled(named.outputs, "Attribute", 'RGBA')
        value = switch(compact.outputs["Result"], per_frame, compact_value(layer, y - 200), -300, y - 100)
        links.new(carrier.outputs["Geometry"], by_index.inputs["Geometry"])
        links.new(value, _enabled(by_index.inputs, "Value", 'RGBA'))
        links.new(corner_index.outputs["Index"], by_index.inputs["Index"])
        links.new(carrier.outputs["Geometry"], nearest.inputs["Mesh"])
        links.new(value, _enabled(nearest.inputs, "Value", 'RGBA'))
        sampled = switch(same_corners.outputs["Result"], _enabled(nearest.outputs, "Value", 'RGBA'),
                         _enabled(by_index.outputs, "Value", 'RGBA'), 0, y)
        links.new(geometry_socket, stored.inputs["Geometry"])
        stored.inputs["Name"].default_value = layer
        links.new(switch(apart.outputs["Result"], value, sampled, 100, y - 100),
                  _enabled(stored.inputs, "Value", 'RGBA'))
        return stored.outputs["Geometry"]

    def either(condition, if_false, if_true, x, y):
        """if_true's geometry where the input condition is on (what it stores is then needed)."""
        chosen = node('GeometryNodeSwitch', x, y, input_type='GEOMETRY')
        links.new(group_in.outputs[condition], _enabled(chosen.inputs, "Switch", 'BOOLEAN'))
        links.new(if_false, _enabled(chosen.inputs, "False", 'GEOMETRY'))
        links.new(if_true, _enabled(chosen.inputs, "True", 'GEOMETRY'))
        return _enabled(chosen.outputs, "Output", 'GEOMETRY')

    def with_back(geometry_socket, layer, back_layer, y):
        front = store(geometry_socket, layer, y)
        return either("Two Sided", front, store(front, back_layer, y - 500), 400, y)

    outgoing = with_back(group_in.outputs["Geometry"], DISPLAY_ATTRIBUTE, BACK_DISPLAY_ATTRIBUTE, 0)
    incoming = with_back(outgoing, LIGHT_ATTRIBUTE, BACK_LIGHT_ATTRIBUTE, -1000)
    def flag(geometry_socket, flag_name, x):
        """Stores a float point attribute flag_name on the geometry; returns (its Value input, geometry)."""
        stored = node('GeometryNodeStoreNamedAttribute', x, data_type='FLOAT', domain='POINT')
        links.new(geometry_socket, stored.inputs["Geometry"])
        stored.inputs["Name"].default_value = flag_name
        return _enabled(stored.inputs, "Value", 'VALUE'), stored.outputs["Geometry"]

    baked, geometry = flag(either("Incoming Light", outgoing, incoming, 600, 0), BAKED_FLAG_ATTRIBUTE, 800)
    baked.default_value = 1.0
    textured, geometry = flag(geometry, TEXTURED_FLAG_ATTRIBUTE, 1000)
    links.new(group_in.outputs["Incoming Light"], textured)
    group_out = node('NodeGroupOutput', 1200)
    links.new(geometry, group_out.inputs["Geometry"])
    return group
