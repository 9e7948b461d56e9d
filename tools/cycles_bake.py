"""Cycles reference bakes into per-corner arrays, for comparing libanimrad with a path tracer.

Runs inside Blender (it touches bpy). Import it from a script run by `blender -b FILE.blend -P ...`:

    sys.path.insert(0, "<repository>/tools"); import cycles_bake
    values = cycles_bake.bake_corners(["Room", "ShortBox"], frames=[1, 2], samples=256)
    values["Room"]           # numpy float32 array, shape (len(frames), corner_count, 3)
    mask = cycles_bake.interior_corners(["Room"], margin=0.05)["Room"]  # bool (corner_count,)
    ours = cycles_bake.corner_attribute(bpy.data.objects["Room"], "radiosity_0001")  # (corners, 3)
    cycles_bake.save(path, values, frames, {("Room", "interior"): mask})  # .npz
    values, frames, extras = cycles_bake.load(path)  # outside Blender too (numpy only)

or run it as a script:

    blender -b FILE.blend -P tools/cycles_bake.py -- --objects Room,ShortBox --frames 1:3 \
        --samples 256 [--seed 0] [--bounces 32] [--emission] [--keep-principled] \
        --output ref.npz [--interior-margin 0.05] [--attributes radiosity_0001,...]

(the .npz holds one array per object, "frames", and with the last two options NAME::interior and
NAME::ATTRIBUTE, the interior mask and the object's existing corner attributes).

What a value is: the outgoing diffuse radiance at the face corner (Blender loop), in the units of
libanimrad's corner radiance (a white emission of strength 1 reads 1.0): Cycles' DIFFUSE bake with
direct + indirect + color, which for a Lambertian surface is rho * Irr / pi, evaluated at the
corner's vertex with the corner's face's shading normal. Emission is not part of it; with
emission=True the EMIT bake is added, so emitters read E + reflected like libanimrad's corners.

How Cycles is set up (bake_settings): path tracing on the CPU, `samples` samples per corner,
adaptive sampling and denoising off, clamping off (0), light threshold 0 (no biased light culling),
`bounces` diffuse and total bounces (glossy, transmission and volume bounces 0, caustics off), the
given seed. The scene's settings are restored afterwards.

Materials, rewired for the bake only (restored afterwards), with lambertian=True (default):
libanimrad reads a Principled BSDF as its Base Color plus its emission, but Cycles' Principled is
not Lambertian (Disney diffuse, a specular layer). Every Principled BSDF becomes Diffuse BSDF
(roughness 0) + Emission fed by the Principled's own Base Color / Emission / Emission Strength
(links kept, keyframed values copied at every frame). Surfaces keep both sides, as Cycles has them
and as libanimrad bakes open surfaces. Objects without a material, or with use_nodes off, are left
as Cycles has them. In a baked file the add-on's "Radiosity Light" group is switched off for the
bake, so Cycles sees the materials as they were.

Each frame: scene.frame_set(frame), then one bake of all the objects together (each into a
temporary FLOAT_COLOR corner attribute, removed afterwards). Cost: about corners x samples paths
per frame and pass.
"""

import argparse
import importlib.util
import os
import sys
from contextlib import contextmanager

import numpy as np

# The names a bake leaves in a file (pure data): a baked file shows its bake in its materials.
_spec = importlib.util.spec_from_file_location(
    "animrad_display_names", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "addon", "display_names.py"))
display_names = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(display_names)

ATTRIBUTE = "cycles_bake_reference"
DEFAULT_BOUNCES = 32

def bake_settings(samples, seed, bounces):
    """The Cycles settings of a reference bake (attribute path -> value)."""
    return {
        "render.engine": "CYCLES", "cycles.device": "CPU", "cycles.samples": int(samples),
        "cycles.use_adaptive_sampling": False, "cycles.use_denoising": False,
        "cycles.sample_clamp_direct": 0.0, "cycles.sample_clamp_indirect": 0.0,
        "cycles.light_sampling_threshold": 0.0,
        "cycles.max_bounces": int(bounces), "cycles.diffuse_bounces": int(bounces),
        "cycles.glossy_bounces": 0, "cycles.transmission_bounces": 0, "cycles.volume_bounces": 0,
        "cycles.transparent_max_bounces": 8, "cycles.caustics_reflective": False,
        "cycles.caustics_refractive": False, "cycles.seed": int(seed), "cycles.use_animated_seed": False,
    }


def _resolve(scene, path):
    owner_path, _, name = path.rpartition(".")
    owner = scene
    for part in owner_path.split("."):
        owner = getattr(owner, part)
    return owner, name


@contextmanager
def scene_settings(scene, settings):
    """Sets the scene's settings (attribute path -> value) for the block, then puts them back."""
    saved = {path: getattr(*_resolve(scene, path)) for path in settings}
    try:
        for path, value in settings.items():
            setattr(*_resolve(scene, path), value)
        yield
    finally:
        for path, value in saved.items():
            setattr(*_resolve(scene, path), value)


@contextmanager
def _materials_as_authored():
    """In a baked file each material shows the bake through the add-on's light group; Cycles must see
    the materials as they were, so the group's switch is 0 for the reference bake."""
    import bpy
    group = bpy.data.node_groups.get(display_names.LIGHT_GROUP_NAME)
    switch = group.nodes.get(display_names.LIGHT_SWITCH_NODE) if group is not None else None
    if switch is None:
        yield
        return
    saved = switch.outputs[0].default_value
    switch.outputs[0].default_value = 0.0
    try:
        yield
    finally:
        switch.outputs[0].default_value = saved


class _ReferenceMaterials:
    """Rewires the file's node materials to libanimrad's surface model for the bake (see the top of
    the file); restore() puts every link back and removes the added nodes."""

    def __init__(self, materials, lambertian):
        self._edits = []      # (node tree, added nodes, original links as (from socket, to socket))
        self._replaced = []   # (Principled, Diffuse, Emission) whose values sync() copies
        for material in materials:
            tree = material.node_tree if material.use_nodes else None
            if tree is None:
                continue
            if lambertian:
                for node in list(tree.nodes):
                    if node.bl_idname == "ShaderNodeBsdfPrincipled" and node.outputs["BSDF"].is_linked:
                        self._replace_principled(tree, node)
        self.sync()

    @staticmethod
    def _inputs(principled, diffuse, emission):
        """(Principled input, replacement input) pairs whose values or links must agree."""
        emission_color = principled.inputs.get("Emission Color") or principled.inputs["Emission"]
        return ((principled.inputs["Base Color"], diffuse.inputs["Color"]),
                (emission_color, emission.inputs["Color"]),
                (principled.inputs["Emission Strength"], emission.inputs["Strength"]))

    def _redirect(self, tree, old_output, new_output, added):
        """Feeds everything old_output fed from new_output instead (undone by restore)."""
        original = [(link.from_socket, link.to_socket) for link in old_output.links]
        for link in list(old_output.links):
            tree.links.remove(link)
        for _, to_socket in original:
            tree.links.new(new_output, to_socket)
        self._edits.append((tree, added, original))

    def _replace_principled(self, tree, principled):
        diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
        diffuse.inputs["Roughness"].default_value = 0.0
        emission = tree.nodes.new("ShaderNodeEmission")
        add = tree.nodes.new("ShaderNodeAddShader")
        tree.links.new(diffuse.outputs["BSDF"], add.inputs[0])
        tree.links.new(emission.outputs["Emission"], add.inputs[1])
        for source, target in self._inputs(principled, diffuse, emission):
            if source.is_linked:
                tree.links.new(source.links[0].from_socket, target)
        self._redirect(tree, principled.outputs["BSDF"], add.outputs["Shader"], (diffuse, emission, add))
        self._replaced.append((principled, diffuse, emission))

    def sync(self):
        """Copies the Principled inputs' current (possibly keyframed) values to the replacements."""
        for principled, diffuse, emission in self._replaced:
            for source, target in self._inputs(principled, diffuse, emission):
                if not source.is_linked:
                    target.default_value = source.default_value

    def restore(self):
        for tree, added, original in reversed(self._edits):
            for node in added:
                tree.nodes.remove(node)
            for from_socket, to_socket in original:
                tree.links.new(from_socket, to_socket)
        self._edits, self._replaced = [], []


def _mesh_objects(names_or_objects):
    import bpy
    objects = []
    for item in names_or_objects:
        obj = bpy.data.objects[item] if isinstance(item, str) else item
        if obj.type != "MESH":
            raise ValueError(f"{obj.name} is not a mesh object")
        objects.append(obj)
    if len({obj.data.name for obj in objects}) != len(objects):
        raise ValueError("two of the objects share one mesh; bake them separately")
    return objects


@contextmanager
def _selected(objects):
    """Selects exactly `objects` (the bake operator bakes the selection); restores the selection."""
    import bpy
    layer = bpy.context.view_layer
    saved_selection = [obj for obj in layer.objects if obj.select_get()]
    saved_active = layer.objects.active
    try:
        for obj in saved_selection:
            obj.select_set(False)
        for obj in objects:
            obj.select_set(True)
        layer.objects.active = objects[0]
        yield
    finally:
        for obj in objects:
            obj.select_set(False)
        for obj in saved_selection:
            obj.select_set(True)
        layer.objects.active = saved_active


def _bake_pass(objects, bake_type, pass_filter):
    import bpy
    bpy.ops.object.bake(type=bake_type, pass_filter=pass_filter, target="VERTEX_COLORS", use_clear=True,
                        use_selected_to_active=False)
    return {obj.name: corner_attribute(obj, ATTRIBUTE) for obj in objects}


def bake_corners(objects, frames, samples, seed=0, bounces=DEFAULT_BOUNCES, emission=False, lambertian=True,
                 settings=None):
    """Bakes Cycles at every corner of `objects` (names or mesh objects) in each of `frames` (scene
    frame numbers) with `samples` samples; returns {object name: float32 array (frames, corners, 3)}.
    settings (attribute path -> value) change bake_settings' for this bake. The current frame, the
    render settings, the materials and the objects' attributes are restored."""
    import bpy
    scene = bpy.context.scene
    objects = _mesh_objects(objects)
    frames = [int(f) for f in frames]
    saved_frame = scene.frame_current
    saved_active = [obj.data.color_attributes.active_color for obj in objects]
    for obj in objects:
        attribute = obj.data.color_attributes.new(ATTRIBUTE, "FLOAT_COLOR", "CORNER")
        obj.data.color_attributes.active_color = attribute
    materials = _ReferenceMaterials(bpy.data.materials, lambertian)
    result = {obj.name: np.zeros((len(frames), len(obj.data.loops), 3), dtype=np.float32) for obj in objects}
    try:
        with scene_settings(scene, {**bake_settings(samples, seed, bounces), **(settings or {})}), _selected(objects), \
                _materials_as_authored():
            for index, frame in enumerate(frames):
                scene.frame_set(frame)
                materials.sync()
                passes = [_bake_pass(objects, "DIFFUSE", {"DIRECT", "INDIRECT", "COLOR"})]
                if emission:
                    passes.append(_bake_pass(objects, "EMIT", set()))
                for values in passes:
                    for name, corners in values.items():
                        result[name][index] += corners
    finally:
        materials.restore()
        for obj, active in zip(objects, saved_active):
            obj.data.color_attributes.remove(obj.data.color_attributes[ATTRIBUTE])
            if active is not None:
                obj.data.color_attributes.active_color = active
        scene.frame_set(saved_frame)
    return result


def interior_corners(objects, margin):
    """{object name: bool array (corners,)}: True where no surface of the scene's visible meshes
    that is not in the corner's own face's plane (same plane, same facing) comes within `margin`
    of the corner's vertex. Leaves out corners on creases and contacts (room edges, where a box
    stands on the floor, next to a lamp), where Cycles' shading point (exactly at the vertex) and
    libanimrad's receiver (inset into the face) see different geometry. Evaluated at the current
    frame, in world space."""
    import bpy
    from mathutils.bvhtree import BVHTree
    depsgraph = bpy.context.evaluated_depsgraph_get()
    vertices, polygons = [], []
    for obj in bpy.context.scene.objects:
        if obj.type != "MESH" or not obj.visible_get():
            continue
        mesh = obj.evaluated_get(depsgraph).data
        first = len(vertices)
        vertices.extend(obj.matrix_world @ v.co for v in mesh.vertices)
        polygons.extend([first + i for i in polygon.vertices] for polygon in mesh.polygons)
    tree = BVHTree.FromPolygons(vertices, polygons, epsilon=0.0)
    result = {}
    for obj in _mesh_objects(objects):
        mesh = obj.data
        rotation = obj.matrix_world.to_3x3().inverted().transposed()
        normals = [(rotation @ polygon.normal).normalized() for polygon in mesh.polygons]
        loop_face = np.empty(len(mesh.loops), dtype=np.int64)
        for polygon in mesh.polygons:
            loop_face[polygon.loop_start:polygon.loop_start + polygon.loop_total] = polygon.index
        interior = np.zeros(len(mesh.loops), dtype=bool)
        for loop in mesh.loops:
            point = obj.matrix_world @ mesh.vertices[loop.vertex_index].co
            normal = normals[loop_face[loop.index]]
            interior[loop.index] = all(
                hit_normal.dot(normal) > 1.0 - 1e-6 and abs(normal.dot(location - point)) <= 1e-6
                for location, hit_normal, _, _ in tree.find_nearest_range(point, margin))
        result[obj.name] = interior
    return result


def corner_attribute(obj, name):
    """The RGB values of obj's FLOAT_COLOR corner attribute `name` (float32 array (corners, 3))."""
    attribute = obj.data.attributes[name]
    if attribute.domain != "CORNER":
        raise ValueError(f"{obj.name}: attribute {name} is not on face corners")
    rgba = np.empty(4 * len(attribute.data), dtype=np.float32)
    attribute.data.foreach_get("color", rgba)
    return rgba.reshape(-1, 4)[:, :3].copy()


EXTRA_SEPARATOR = "::"


def save(path, values, frames, extras=None):
    """Writes bake_corners' result to an .npz: one array per object name, "frames", and each
    extras[(object name, key)] array under "NAME::KEY"."""
    arrays = {f"{name}{EXTRA_SEPARATOR}{key}": array for (name, key), array in (extras or {}).items()}
    np.savez(path, frames=np.asarray(list(frames), dtype=np.int64), **values, **arrays)


def load(path):
    """(values, frames, extras) from a file written by save() (numpy only, no Blender needed)."""
    with np.load(path) as data:
        frames = [int(f) for f in data["frames"]]
        values, extras = {}, {}
        for key in data.files:
            if EXTRA_SEPARATOR in key:
                name, _, extra = key.partition(EXTRA_SEPARATOR)
                extras[(name, extra)] = data[key]
            elif key != "frames":
                values[key] = data[key]
        return values, frames, extras


def figures(ours, references):
    """(relative RMS, bias, reference noise) of ours against the mean of two references (arrays of
    the same shape)."""
    reference = 0.5 * (references[0] + references[1])
    norm = np.linalg.norm(reference)
    relative_rms = np.linalg.norm(ours - reference) / norm
    bias = (ours - reference).sum() / reference.sum()
    noise = np.linalg.norm(references[0] - references[1]) / norm / 2.0
    return float(relative_rms), float(bias), float(noise)


def _frame_range(text):
    first, _, last = text.partition(":")
    return list(range(int(first), int(last or first) + 1))


def main(argv):
    parser = argparse.ArgumentParser(prog="blender -b FILE.blend -P tools/cycles_bake.py --",
                                     description="Bake Cycles into per-corner arrays (.npz).")
    parser.add_argument("--objects", required=True, help="comma-separated mesh object names")
    parser.add_argument("--frames", type=_frame_range, default=None, help="A:B inclusive [current frame]")
    parser.add_argument("--samples", type=int, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bounces", type=int, default=DEFAULT_BOUNCES)
    parser.add_argument("--emission", action="store_true", help="add the EMIT bake (emitters read E)")
    parser.add_argument("--keep-principled", action="store_true", help="do not rewire Principled BSDFs")
    parser.add_argument("--interior-margin", type=float, default=None,
                        help="also write NAME::interior (interior_corners with this margin)")
    parser.add_argument("--attributes", default="",
                        help="comma-separated corner color attributes to write as NAME::ATTRIBUTE")
    parser.add_argument("--output", required=True, help="the .npz to write")
    arguments = parser.parse_args(argv)
    import bpy
    names = arguments.objects.split(",")
    frames = arguments.frames or [bpy.context.scene.frame_current]
    extras = {}
    if arguments.interior_margin is not None:
        extras.update(((name, "interior"), mask)
                      for name, mask in interior_corners(names, arguments.interior_margin).items())
    for attribute in filter(None, arguments.attributes.split(",")):
        extras.update(((name, attribute), corner_attribute(bpy.data.objects[name], attribute)) for name in names)
    values = bake_corners(names, frames, arguments.samples, arguments.seed, arguments.bounces,
                          arguments.emission, not arguments.keep_principled)
    save(arguments.output, values, frames, extras)


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
