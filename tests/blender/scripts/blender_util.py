"""Helpers shared by the inspection scripts that the tests run inside Blender."""

import hashlib
import json
import math
import sys
from array import array

RADIOSITY_PREFIX = "radiosity_"
ADDON_PACKAGE = "animated_radiosity"


def repository():
    """The repository's root folder."""
    import os
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def load_addon(before_register=None):
    """Registers addon/ from the repository exactly as bake.py does (bake.py imported, not run)."""
    import importlib.util
    import os
    spec = importlib.util.spec_from_file_location("bake", os.path.join(repository(), "bake.py"))
    bake = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bake)
    return bake.load_addon(before_register)


def quit_blender():
    """Quits a windowed Blender without saving its preferences: a factory-startup session would
    otherwise write them into the machine's own config folder (Blender 3.4)."""
    import bpy
    bpy.context.preferences.use_preferences_save = False
    bpy.ops.wm.quit_blender()


def arguments():
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def addon_loaded():
    """Whether the add-on is enabled or imported in this Blender (it must not be, to prove that a
    baked file plays back on its own)."""
    import bpy
    return ADDON_PACKAGE in bpy.context.preferences.addons or ADDON_PACKAGE in sys.modules


def emit(result):
    """The one line the test parses (blender_run.run_script)."""
    print("RESULT " + json.dumps(result), flush=True)


def render_still(scene, size, out_path):
    """Renders the scene's camera at size x size pixels to out_path (32-bit OpenEXR: linear, the view
    transform does not enter); returns its RGBA pixels, flattened, row by row from the bottom."""
    import bpy
    scene.render.resolution_x = scene.render.resolution_y = int(size)
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'OPEN_EXR'
    scene.render.image_settings.color_depth = '32'
    scene.render.filepath = out_path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(out_path)
    pixels = array("f", bytes(4 * len(image.pixels)))
    image.pixels.foreach_get(pixels)
    return pixels


def exported_scene(frames):
    """The add-on's export of the open file's frames (the add-on loaded): its SceneData."""
    import bpy
    steps = sys.modules[ADDON_PACKAGE].export.gather(bpy.context, frames)
    try:
        while True:
            next(steps)
    except StopIteration as finished:
        return finished.value


def rgb_values(attribute):
    """The RGB triples of a color attribute, flattened (alpha dropped)."""
    rgba = array("f", bytes(4 * 4 * len(attribute.data)))
    attribute.data.foreach_get("color", rgba)
    return [value for index, value in enumerate(rgba) if index % 4 != 3]


def summary(values):
    """Finiteness and per-channel min / max / mean of flattened RGB values."""
    channels = [values[c::3] for c in range(3)]
    count = len(channels[0])
    return {
        "count": count,
        "finite": all(math.isfinite(v) for v in values),
        "min": [min(ch) if count else None for ch in channels],
        "max": [max(ch) if count else None for ch in channels],
        "mean": [math.fsum(ch) / count if count else None for ch in channels],
    }


def radiosity_attributes(mesh):
    """The per-frame attributes of the front's outgoing light (radiosity_NNNN), without the backs'
    (radiosity_back_NNNN) or the incoming light's (radiosity_light_NNNN)."""
    return sorted(a.name for a in mesh.attributes
                  if a.name.startswith(RADIOSITY_PREFIX) and a.name[len(RADIOSITY_PREFIX):].isdigit())


def attribute_digest(attribute):
    """A digest of an attribute's values (colors, or whatever its single value property is)."""
    key = "color" if attribute.data_type in ("FLOAT_COLOR", "BYTE_COLOR") else \
        "vector" if attribute.data_type in ("FLOAT_VECTOR", "FLOAT2") else "value"
    values = [tuple(getattr(item, key)) if key != "value" else item.value for item in attribute.data]
    return hashlib.sha256(repr(values).encode()).hexdigest()


def material_state(material):
    """A material's node and link sets (with the sockets and mute state of each link)."""
    tree = material.node_tree if material.use_nodes else None
    return {
        "use_nodes": material.use_nodes,
        "nodes": sorted([node.name, node.bl_idname] for node in tree.nodes) if tree else [],
        "links": sorted([link.from_node.name, link.from_socket.identifier, link.to_node.name,
                         link.to_socket.identifier, link.is_muted] for link in tree.links) if tree else [],
        "light_groups": sum(1 for node in tree.nodes if node.bl_idname == "ShaderNodeGroup"
                            and node.node_tree and "animrad_light_version" in node.node_tree) if tree else 0,
    }


def snapshot():
    """Everything a bake may touch in the open file, comparable with ==."""
    import bpy
    scene = bpy.context.scene
    view_layer = bpy.context.view_layer
    state = {
        "frame": scene.frame_current,
        "view_transform": scene.view_settings.view_transform,
        "material_override": view_layer.material_override.name if view_layer.material_override else None,
        "data": {kind: sorted(item.name for item in getattr(bpy.data, kind))
                 for kind in ("objects", "meshes", "materials", "node_groups", "images")},
        "material_trees": {m.name: material_state(m) for m in bpy.data.materials if m.library is None},
        "objects": {},
    }
    carriers = [o for o in bpy.data.objects if o.get("animrad_carrier_of") is not None]  # in no scene
    for obj in list(scene.objects) + carriers:
        entry = {"modifiers": [(m.name, m.type, m.node_group.name if getattr(m, "node_group", None) else None,
                                m.show_viewport, getattr(m, "levels", None),
                                sorted((k, repr(getattr(v, "name", v))) for k, v in m.items()) if m.type == 'NODES' else [])
                               for m in obj.modifiers],
                 "materials": [slot.material.name if slot.material else None for slot in obj.material_slots]}
        if obj.type == "MESH":
            mesh = obj.data
            entry["attributes"] = {a.name: [a.domain, a.data_type, attribute_digest(a)] for a in mesh.attributes}
            entry["active_color"] = mesh.color_attributes.active_color.name if mesh.color_attributes.active_color \
                else None
            entry["render_color_index"] = mesh.color_attributes.render_color_index
        state["objects"][obj.name] = entry
    return state
