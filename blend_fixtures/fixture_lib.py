"""Shared building blocks for the fixture generators (run inside Blender).

Every generator builds its scene from scratch with these helpers, so a fixture depends only on its
script and this module. Geometry is built as plain vertex/face lists (MeshBuilder) and turned into a
Blender mesh once; vertices are shared by position so rooms are closed, crack-free surfaces.
Polygons wind counter-clockwise around their normal: that side receives and emits.
"""

import os
import sys

import bpy
from mathutils import Vector

# Classic Cornell box reflectances.
WHITE = (0.73, 0.73, 0.73)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)
GRAY = (0.5, 0.5, 0.5)


def output_path():
    """The single argument after `--`: the .blend file to write."""
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) != 1:
        raise SystemExit("usage: blender -b --factory-startup -P make_<name>.py -- OUT.blend")
    return os.path.abspath(args[0])


def new_scene(frame_start, frame_end):
    """An empty scene rendered by Cycles over frame_start..frame_end, lit by nothing but its meshes."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 32
    scene.cycles.use_denoising = False  # Debian's Blender is built without OpenImageDenoise
    scene.render.resolution_x = 320
    scene.render.resolution_y = 180
    scene.render.resolution_percentage = 100
    scene.frame_start = frame_start
    scene.frame_end = frame_end
    scene.frame_set(frame_start)
    world = bpy.data.worlds.new("World")
    world.color = (0.0, 0.0, 0.0)
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    return scene


def save(path):
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)


# --- materials --------------------------------------------------------------------------------

def principled_emission_socket(bsdf):
    """Principled BSDF's emission color input: "Emission" up to 3.x, "Emission Color" from 4.0."""
    return bsdf.inputs.get("Emission Color") or bsdf.inputs["Emission"]


def principled(name, base_color, emission_color=(0.0, 0.0, 0.0), emission_strength=0.0):
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*base_color, 1.0)
    principled_emission_socket(bsdf).default_value = (*emission_color, 1.0)
    bsdf.inputs["Emission Strength"].default_value = emission_strength
    material.diffuse_color = (*base_color, 1.0)
    return material


def _single_shader(name, node_type, color):
    """A material whose output is one shader node of node_type (in place of the Principled BSDF),
    its Color set: (material, shader)."""
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    shader = nodes.new(node_type)
    shader.inputs["Color"].default_value = (*color, 1.0)
    material.node_tree.links.new(shader.outputs[0], nodes["Material Output"].inputs["Surface"])
    return material, shader


def emission(name, color, strength):
    """A pure Emission shader material (it reflects nothing)."""
    material, shader = _single_shader(name, "ShaderNodeEmission", color)
    shader.inputs["Strength"].default_value = strength
    return material


def diffuse(name, color):
    """A Diffuse BSDF material: Lambertian in Cycles too, so a comparison needs no rewiring."""
    material, _shader = _single_shader(name, "ShaderNodeBsdfDiffuse", color)
    material.diffuse_color = (*color, 1.0)
    return material


def textured_diffuse(name, width, height, color_at):
    """A Diffuse BSDF material whose Color is an Image Texture (on the UV map) of a packed
    width x height image named name + "Image", color_at(row, column) giving each pixel's RGB as
    stored (sRGB-encoded bytes)."""
    image = bpy.data.images.new(name + "Image", width, height, alpha=False)
    image.pixels = [value for row in range(height) for column in range(width)
                    for value in (*color_at(row, column), 1.0)]
    image.pack()
    material = diffuse(name, (1.0, 1.0, 1.0))
    texture = material.node_tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    material.node_tree.links.new(texture.outputs["Color"], material.node_tree.nodes["Diffuse BSDF"].inputs["Color"])
    return material


def principled_bsdf(material):
    return material.node_tree.nodes["Principled BSDF"]


def keyframe_socket(socket, frame, value, interpolation):
    """Keys a node socket's default_value at frame and gives the new key the interpolation."""
    socket.default_value = value
    socket.keyframe_insert("default_value", frame=frame)
    set_interpolation(socket.id_data, interpolation)


def set_interpolation(datablock, interpolation):
    """Every key of datablock's action gets interpolation ('CONSTANT', 'LINEAR', 'BEZIER')."""
    for fcurve in datablock.animation_data.action.fcurves:
        for key in fcurve.keyframe_points:
            key.interpolation = interpolation


# --- geometry ---------------------------------------------------------------------------------

def subdivide(a, b, step):
    """Points from a to b (both included) at spacing close to step."""
    count = max(1, round((b - a) / step))
    return [a + (b - a) * i / count for i in range(count + 1)]


def breaks(stops, step):
    """Grid lines through every value of stops (sorted), subdivided at about step in between, so
    openings land on grid lines without sliver cells."""
    points = [stops[0]]
    for a, b in zip(stops, stops[1:]):
        points.extend(subdivide(a, b, step)[1:])
    return points


class MeshBuilder:
    """Collects quads with per-face material slot indices; vertices are shared by position."""

    def __init__(self):
        self.vertices = []
        self.vertex_index = {}
        self.faces = []
        self.face_materials = []

    def vertex(self, co):
        key = tuple(round(c, 6) for c in co)
        index = self.vertex_index.get(key)
        if index is None:
            index = self.vertex_index[key] = len(self.vertices)
            self.vertices.append(key)
        return index

    def plane(self, axis, coordinate, normal_sign, breaks_a, breaks_b, material=0, hole=None):
        """A grid of quads in the plane {p[axis] = coordinate}, normal along +/- that axis.

        breaks_a and breaks_b are the grid lines along the next two axes in cyclic order
        (axis+1, axis+2). hole (a0, a1, b0, b1) leaves out the cells inside that rectangle."""
        a_axis, b_axis = (axis + 1) % 3, (axis + 2) % 3
        for i in range(len(breaks_a) - 1):
            for j in range(len(breaks_b) - 1):
                if hole is not None:
                    a_mid = 0.5 * (breaks_a[i] + breaks_a[i + 1])
                    b_mid = 0.5 * (breaks_b[j] + breaks_b[j + 1])
                    if hole[0] < a_mid < hole[1] and hole[2] < b_mid < hole[3]:
                        continue
                corners = []
                for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0.0, 0.0, 0.0]
                    p[axis] = coordinate
                    p[a_axis] = breaks_a[i + da]
                    p[b_axis] = breaks_b[j + db]
                    corners.append(self.vertex(p))
                # (a, b) counter-clockwise is counter-clockwise around +axis (e_a x e_b = e_axis).
                self.faces.append(corners if normal_sign > 0 else corners[::-1])
                self.face_materials.append(material)

    def box(self, lo, hi, step, inward=False, materials=None, omit=(), holes=None):
        """The six sides of an axis-aligned box, normals outward (or inward for rooms).

        Sides are named (axis, side) with side -1 for the low and +1 for the high coordinate.
        materials maps a side to a slot index (default 0); omit lists sides left out; holes maps a
        side to an opening rectangle in that side's (axis+1, axis+2) coordinates."""
        materials = materials or {}
        holes = holes or {}
        for axis in range(3):
            a_axis, b_axis = (axis + 1) % 3, (axis + 2) % 3
            for side in (-1, 1):
                if (axis, side) in omit:
                    continue
                hole = holes.get((axis, side))
                stops_a, stops_b = [lo[a_axis], hi[a_axis]], [lo[b_axis], hi[b_axis]]
                if hole is not None:
                    stops_a = sorted({lo[a_axis], hole[0], hole[1], hi[a_axis]})
                    stops_b = sorted({lo[b_axis], hole[2], hole[3], hi[b_axis]})
                normal_sign = -side if inward else side
                self.plane(axis, hi[axis] if side > 0 else lo[axis], normal_sign,
                           breaks(stops_a, step), breaks(stops_b, step),
                           materials.get((axis, side), 0), hole)

    def to_object(self, name, materials, location=(0.0, 0.0, 0.0)):
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(self.vertices, [], self.faces)
        for slot in materials:
            mesh.materials.append(slot)
        mesh.polygons.foreach_set("material_index", self.face_materials)
        mesh.update()
        obj = bpy.data.objects.new(name, mesh)
        obj.location = location
        bpy.context.scene.collection.objects.link(obj)
        return obj


def box_object(name, lo, hi, step, material, inward=False, omit=()):
    builder = MeshBuilder()
    builder.box(lo, hi, step, inward=inward, omit=omit)
    return builder.to_object(name, [material])


def ceiling_panel(name, center, size, step, material):
    """A horizontal square panel facing down (-z), e.g. an emitter just under a ceiling."""
    half = 0.5 * size
    builder = MeshBuilder()
    builder.plane(2, 0.0, -1, subdivide(-half, half, step), subdivide(-half, half, step))
    return builder.to_object(name, [material], location=center)


def add_camera(location, look_at, lens=24.0):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.lens = lens
    camera.location = location
    camera.rotation_euler = (Vector(look_at) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.collection.objects.link(camera)
    bpy.context.scene.camera = camera
    return camera


def lit_room(step=0.2, omit=()):
    """The shared 4 x 4 x 2.5 m white room (object "Room") of the animated fixtures, with a camera.

    Returns the white material so callers can reuse it."""
    white = principled("White", WHITE)
    builder = MeshBuilder()
    builder.box((-2.0, -2.0, 0.0), (2.0, 2.0, 2.5), step, inward=True, omit=omit)
    builder.to_object("Room", [white])
    add_camera((1.9, -1.9, 2.0), (-0.5, 0.5, 0.6))
    return white


def window_room(step, ground_step=1.0):
    """The world fixtures' 3 x 3 x 2.5 m white room "Room" (Diffuse BSDF, faces of about step) with
    a window in its +x wall, a white box "Block" on the floor and a gray ground "Ground" (a 12 m
    square of ground_step faces just under the floor) outside."""
    white, gray = diffuse("White", WHITE), diffuse("Gray", (0.3, 0.3, 0.3))
    room = MeshBuilder()
    # Side (0, 1) is the +x wall; its opening is in its (y, z) coordinates.
    room.box((-1.5, -1.5, 0.0), (1.5, 1.5, 2.5), step, inward=True, holes={(0, 1): (-0.75, 0.75, 0.75, 1.75)})
    room.to_object("Room", [white])
    box_object("Block", (-0.2, -0.3, 0.0), (0.4, 0.3, 0.5), 0.1, white)
    ground = MeshBuilder()
    ground.plane(2, -0.01, 1, subdivide(-6.0, 6.0, ground_step), subdivide(-6.0, 6.0, ground_step))
    ground.to_object("Ground", [gray])


def cornell_room():
    """The Cornell fixtures' 2 x 2 x 2 m room "Room", open at the front (-y): white, with a red left
    and a green right wall as per-face material slots. Returns the white material."""
    white, red, green = principled("White", WHITE), principled("Red", RED), principled("Green", GREEN)
    room = MeshBuilder()
    room.box((-1.0, -1.0, 0.0), (1.0, 1.0, 2.0), 0.1, inward=True,
             materials={(0, -1): 1, (0, 1): 2}, omit=[(1, -1)])
    room.to_object("Room", [white, red, green])
    return white


def cornell_light():
    """The Cornell room's ceiling panel "Light" (Emission of radiance (1, 0.85, 0.65) x 12) and the
    camera looking in, added after the room's contents as the fixtures have them."""
    ceiling_panel("Light", (0.0, 0.0, 1.98), 0.5, 0.25, emission("LightEmission", (1.0, 0.85, 0.65), 12.0))
    add_camera((0.0, -3.6, 1.0), (0.0, 0.0, 1.0), lens=35.0)


def static_lamp():
    """A fixed emissive ceiling panel "Lamp" for rooms whose light does not change."""
    lamp = emission("LampEmission", (1.0, 1.0, 1.0), 10.0)
    return ceiling_panel("Lamp", (0.0, 0.0, 2.49), 0.6, 0.2, lamp)
