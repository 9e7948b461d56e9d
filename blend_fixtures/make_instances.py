"""instances.blend: the Cornell room (fixture_lib.cornell_room) holding instances, which
light and shadow the room but keep no results of their own:

"Crate" (a box in the collection "Props", which the view layer excludes, as set dressing kept
apart usually is) instanced by the empties "CrateLeft" and "CrateRight" (collection instances);
"Studs", a plane whose Geometry Nodes put a small cube on each of its four corners; "Light" the
ceiling panel. Frames 1..2: "CrateRight" slides along y.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fixture_lib as fx  # noqa: E402

fx.new_scene(1, 2)
white = fx.cornell_room()

scene = bpy.context.scene
props = bpy.data.collections.new("Props")
scene.collection.children.link(props)
crate = fx.box_object("Crate", (-0.15, -0.15, 0.0), (0.15, 0.15, 0.4), 0.1, white)
for collection in list(crate.users_collection):
    collection.objects.unlink(crate)
props.objects.link(crate)
bpy.context.view_layer.layer_collection.children["Props"].exclude = True
for name, location in (("CrateLeft", (-0.5, 0.3, 0.0)), ("CrateRight", (0.5, -0.2, 0.0))):
    empty = bpy.data.objects.new(name, None)
    empty.instance_type, empty.instance_collection = 'COLLECTION', props
    empty.location = location
    scene.collection.objects.link(empty)
slide = scene.objects["CrateRight"]
for frame, y in ((1, -0.2), (2, 0.2)):
    slide.location.y = y
    slide.keyframe_insert("location", index=1, frame=frame)

studs = fx.MeshBuilder()
studs.plane(2, 0.0, 1, fx.subdivide(-0.2, 0.2, 0.4), fx.subdivide(-0.2, 0.2, 0.4))
studs = studs.to_object("Studs", [white], location=(0.0, 0.5, 1.2))
tree = bpy.data.node_groups.new("Studs", 'GeometryNodeTree')
if hasattr(tree, "interface"):  # 4.0+
    tree.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
else:
    tree.inputs.new('NodeSocketGeometry', "Geometry")
    tree.outputs.new('NodeSocketGeometry', "Geometry")
group_in, group_out = tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')
cube = tree.nodes.new('GeometryNodeMeshCube')
cube.inputs["Size"].default_value = (0.08, 0.08, 0.08)
place = tree.nodes.new('GeometryNodeInstanceOnPoints')
material = tree.nodes.new('GeometryNodeSetMaterial')
material.inputs["Material"].default_value = white
tree.links.new(cube.outputs["Mesh"], material.inputs["Geometry"])
tree.links.new(group_in.outputs[0], place.inputs["Points"])
tree.links.new(material.outputs["Geometry"], place.inputs["Instance"])
tree.links.new(place.outputs["Instances"], group_out.inputs[0])
studs.modifiers.new("Studs", 'NODES').node_group = tree

fx.cornell_light()
fx.save(fx.output_path())
