"""Makes the open file's instances real objects of their own at frame FRAME and saves it as OUT:
the same surfaces in that frame, now objects that keep their results. WHICH is "collections" (the
collection instances: Object > Apply > Make Instances Real, each with its own mesh) or "all" (also
the Geometry Nodes instancers, converted to meshes). Arguments: FRAME WHICH OUT."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

frame, which, out_path = util.arguments()
scene = bpy.context.scene
scene.frame_set(int(frame))
instancers = [o for o in scene.objects
              if o.is_instancer or (which == "all" and any(m.type == 'NODES' for m in o.modifiers))]
names = sorted(o.name for o in instancers)
for obj in instancers:
    for other in scene.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj
    if obj.type == 'EMPTY':
        bpy.ops.object.duplicates_make_real()
        continue
    for modifier in obj.modifiers:  # Convert keeps only real geometry: realize the instances first
        tree = modifier.node_group
        output = next(node for node in tree.nodes if node.bl_idname == 'NodeGroupOutput')
        realize = tree.nodes.new('GeometryNodeRealizeInstances')
        tree.links.new(output.inputs[0].links[0].from_socket, realize.inputs[0])
        tree.links.new(realize.outputs[0], output.inputs[0])
    bpy.ops.object.convert(target='MESH')
for obj in scene.objects:
    obj.animation_data_clear()  # the made-real copies hold this frame only
    if obj.type == 'MESH' and obj.data.users > 1:
        obj.data = obj.data.copy()
bpy.ops.wm.save_as_mainfile(filepath=out_path)
util.emit({"instancers": names, "meshes": sorted(o.name for o in scene.objects if o.type == 'MESH')})
