"""Hostile scenes for tests/blender/test_hostile.py, written at test time (not committed):

    blender -b --factory-startup -P make_hostile.py -- OUT_DIR [KIND ...]

writes OUT_DIR/KIND.blend for every kind (default: all of KINDS). Most kinds are a lit floor (a 2 m
floor "Floor" under a 1 m emissive panel "Lamp", frames 1..2) plus one object that is the problem;
each kind's docstring says what it holds and the test says what the bake must do with it.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402


def _mesh_object(name, vertices, faces, material=None, edges=()):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, list(edges), faces)
    if material is not None:
        mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _square(name, z, half, material, facing_up=True):
    corners = [(-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)]
    return _mesh_object(name, corners, [[0, 1, 2, 3] if facing_up else [3, 2, 1, 0]], material)


def _lit_floor(frame_end=2, lamp=True):
    fx.new_scene(1, frame_end)
    white = fx.principled("White", fx.WHITE)
    builder = fx.MeshBuilder()
    builder.plane(2, 0.0, 1, fx.subdivide(-1.0, 1.0, 0.5), fx.subdivide(-1.0, 1.0, 0.5))
    builder.to_object("Floor", [white])
    if lamp:
        _square("Lamp", 1.0, 0.5, fx.emission("LampEmission", (1.0, 1.0, 1.0), 5.0), facing_up=False)
    return white


def nan_vertex():
    """A quad "NanVertex" with a NaN x coordinate."""
    white = _lit_floor()
    _square("NanVertex", 0.5, 0.2, white).data.vertices[0].co.x = float("nan")


def inf_vertex():
    """A quad "InfVertex" with an infinite z coordinate."""
    white = _lit_floor()
    _square("InfVertex", 0.5, 0.2, white).data.vertices[2].co.z = float("inf")


def degenerate():
    """"Degenerate": one proper quad, a triangle on a line and a quad whose corners coincide."""
    white = _lit_floor()
    vertices = [(-0.2, -0.2, 0.5), (0.2, -0.2, 0.5), (0.2, 0.2, 0.5), (-0.2, 0.2, 0.5),
                (0.3, 0.0, 0.5), (0.4, 0.0, 0.5), (0.5, 0.0, 0.5),
                (0.6, 0.6, 0.5), (0.6, 0.6, 0.5), (0.6, 0.6, 0.5), (0.6, 0.6, 0.5)]
    _mesh_object("Degenerate", vertices, [[0, 1, 2, 3], [4, 5, 6], [7, 8, 9, 10]], white)


# An L-shaped outline (unit cells, 1 m above the floor), listed from a corner whose fan of triangles
# would cover the missing quarter: only a real polygon triangulation gets its area right.
L_OUTLINE = [(0.5, 0.0), (0.0, 0.0), (0.0, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)]


def _emitter_material():
    return fx.emission("PanelEmission", (1.0, 1.0, 1.0), 5.0)


def concave():
    """The only emitter is "Concave", one L-shaped n-gon (6 corners) facing the floor."""
    _lit_floor(lamp=False)
    vertices = [(x, y, 1.0) for x, y in L_OUTLINE]
    _mesh_object("Concave", vertices, [list(range(len(vertices)))[::-1]], _emitter_material())


def concave_reference():
    """The same L as three quads ("Pieces"): what the concave n-gon must light like."""
    _lit_floor(lamp=False)
    cells = [(-0.5, -0.5), (0.0, -0.5), (-0.5, 0.0)]
    vertices, faces = [], []
    for x, y in cells:
        base = len(vertices)
        vertices += [(x, y, 1.0), (x + 0.5, y, 1.0), (x + 0.5, y + 0.5, 1.0), (x, y + 0.5, 1.0)]
        faces.append([base + 3, base + 2, base + 1, base])
    _mesh_object("Pieces", vertices, faces, _emitter_material())


def edges_only():
    """"Wire": vertices and edges, no faces."""
    _lit_floor()
    _mesh_object("Wire", [(0.0, 0.0, 0.5), (0.3, 0.0, 0.5), (0.3, 0.3, 0.5)], [], edges=[(0, 1), (1, 2)])


def empty_scene():
    """No objects at all."""
    fx.new_scene(1, 2)


def no_emitters():
    """"Floor" and a box "Crate", nothing emits and there are no lights."""
    white = _lit_floor(lamp=False)
    fx.box_object("Crate", (-0.2, -0.2, 0.0), (0.2, 0.2, 0.4), 0.4, white)


def _light(name, kind, energy, location=(0.0, 0.0, 1.5)):
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    light.data.energy = energy
    light.location = location
    bpy.context.scene.collection.objects.link(light)
    return light


def powerless_light():
    """"Floor" under a point light "Dark" of power 0, nothing emissive."""
    _lit_floor(lamp=False)
    _light("Dark", 'POINT', 0.0)


def sun_only():
    """"Floor" lit only by a sun "Sun" of strength 1 (a sun has no position: it lights from anywhere)."""
    _lit_floor(lamp=False)
    _light("Sun", 'SUN', 1.0, location=(0.0, 0.0, -10.0))


def light_from_zero():
    """"Floor" under a point light "Rising" whose power is keyed 0 in frame 1 and 100 W in frame 2."""
    _lit_floor(lamp=False)
    rising = _light("Rising", 'POINT', 0.0)
    for frame, energy in ((1, 0.0), (2, 100.0)):
        rising.data.energy = energy
        rising.data.keyframe_insert("energy", frame=frame)
    fx.set_interpolation(rising.data, "CONSTANT")


def bright_base_color():
    """"Bright": a quad whose Base Color is 4 (reflecting more than it receives)."""
    _lit_floor()
    _square("Bright", 0.5, 0.2, fx.principled("TooBright", (4.0, 4.0, 4.0)), facing_up=False)


def transparent():
    """"Glass": a quad whose Principled BSDF has Alpha 0.3."""
    _lit_floor()
    glass = fx.principled("SeeThrough", fx.WHITE)
    fx.principled_bsdf(glass).inputs["Alpha"].default_value = 0.3
    _square("Glass", 0.5, 0.2, glass, facing_up=False)


def diffuse_invisible():
    """"Ghost": a quad that Cycles' diffuse rays do not see (Object > Visibility > Ray Visibility)."""
    white = _lit_floor()
    _square("Ghost", 0.5, 0.2, white, facing_up=False).visible_diffuse = False


def no_material():
    """"Bare": a quad without any material slot."""
    _lit_floor()
    _square("Bare", 0.5, 0.2, None)


def shared_mesh(white=None):
    """"Left" and "Right" use the same mesh data "SharedQuad" (linked duplicates, Alt+D), "Right"
    higher and so lit differently."""
    white = white or _lit_floor()
    left = _square("Left", 0.5, 0.1, white)
    left.data.name = "SharedQuad"
    left.location.x = -0.5
    right = bpy.data.objects.new("Right", left.data)
    right.location = (0.5, 0.0, 0.3)
    bpy.context.scene.collection.objects.link(right)


def scale_flip(white=None):
    """"Flipping": a quad whose x scale is keyed 1 in frame 1 and -1 in frame 2 (mirrored midway)."""
    white = white or _lit_floor()
    flipping = _square("Flipping", 0.5, 0.1, white)
    for frame, scale in ((1, 1.0), (2, -1.0)):
        flipping.scale.x = scale
        flipping.keyframe_insert("scale", index=0, frame=frame)


def topology_build(white=None):
    """"Growing": a 4 x 4 grid under a Build modifier, no faces in frame 1, all 16 by frame 5."""
    white = white or _lit_floor(frame_end=6)
    builder = fx.MeshBuilder()
    builder.plane(2, 0.5, 1, fx.subdivide(-0.3, 0.3, 0.15), fx.subdivide(-0.3, 0.3, 0.15))
    growing = builder.to_object("Growing", [white])
    build = growing.modifiers.new("Build", 'BUILD')
    build.frame_start, build.frame_duration = 1, 4


def topology_array(white=None):
    """"Arrayed": a quad under an Array modifier whose count is keyed 1 in frame 1 and 3 in frame 4."""
    white = white or _lit_floor(frame_end=4)
    arrayed = _square("Arrayed", 0.5, 0.1, white)
    array = arrayed.modifiers.new("Array", 'ARRAY')
    for frame, count in ((1, 1), (4, 3)):
        array.count = count
        array.keyframe_insert("count", frame=frame)


def several_problems():
    """The objects of scale_flip, topology_build and topology_array in one scene: three problems."""
    white = _lit_floor(frame_end=6)
    for add in (scale_flip, topology_build, topology_array):
        add(white)


def huge_frames():
    """"Huge": a moving 300 x 300 grid (90000 faces) under the lamp; over 9999 frames its per-frame
    positions and normals alone would take about 54 GB."""
    white = _lit_floor()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=301, y_subdivisions=301, size=1.5, location=(0.0, 0.0, 0.3))
    huge = bpy.context.active_object
    huge.name = "Huge"
    huge.data.materials.append(white)
    for frame, x in ((1, 0.0), (2, 0.1)):
        huge.location.x = x
        huge.keyframe_insert("location", frame=frame)


KINDS = {function.__name__: function for function in (
    nan_vertex, inf_vertex, degenerate, concave, concave_reference, edges_only, empty_scene, no_emitters,
    powerless_light, sun_only, light_from_zero, bright_base_color, transparent, diffuse_invisible, no_material,
    shared_mesh, scale_flip, topology_build,
    topology_array, several_problems, huge_frames)}


def main(argv):
    if not argv or any(kind not in KINDS for kind in argv[1:]):
        raise SystemExit("usage: blender -b --factory-startup -P make_hostile.py -- OUT_DIR [KIND ...]; kinds: "
                         + ", ".join(KINDS))
    folder = os.path.abspath(argv[0])
    os.makedirs(folder, exist_ok=True)
    for kind in argv[1:] or list(KINDS):
        KINDS[kind]()
        fx.save(os.path.join(folder, kind + ".blend"))


main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
