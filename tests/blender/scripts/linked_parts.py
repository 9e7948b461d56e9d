"""What a bake of blend_fixtures/linked.blend kept, and what Remove Bake leaves. Argument: the case.

  make-local OUT   saves the open file with everything made local (objects, meshes, materials) as OUT;
  inspect          the open baked file: per object, whether it holds a bake, its display modifier's
                   carrier and the carrier's radiosity_0001 (corner RGB, flattened), or the mesh's own,
                   and the linked mesh's attribute names; then Remove Bake of every object and the same
                   again.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

OBJECTS = ("Crate", "Shelf", "Room")


def make_local(output):
    bpy.ops.object.select_all(action='SELECT')
    bpy.ops.object.make_local(type='ALL')
    bpy.ops.wm.save_as_mainfile(filepath=output)
    return {"libraries": len(bpy.data.libraries), "linked": [o.name for o in bpy.data.objects if o.library]}


def state(writeback):
    objects = {}
    for name in OBJECTS:
        obj = bpy.data.objects[name]
        modifier = obj.modifiers.get(writeback.DISPLAY_MODIFIER_NAME)
        carrier = sys.modules[util.ADDON_PACKAGE].carriers.carrier_in(modifier) if modifier is not None else None
        holder = carrier.data if carrier is not None else obj.data
        attribute = holder.attributes.get("radiosity_0001")
        objects[name] = {"baked": writeback.is_baked(obj), "carrier": carrier.name if carrier else None,
                         "linked_mesh": obj.data.library is not None,
                         "mesh_attributes": sorted(a.name for a in obj.data.attributes),
                         "radiosity_0001": util.rgb_values(attribute) if attribute is not None else None}
    carriers = sorted(o.name for o in bpy.data.objects if o.name.endswith(" Radiosity"))
    return {"objects": objects, "carriers": carriers, "file_has_bake": writeback.file_has_bake()}


def inspect():
    util.load_addon()
    writeback = sys.modules[util.ADDON_PACKAGE].writeback
    baked = state(writeback)
    removed_count = writeback.remove_bake(list(bpy.data.objects))
    return {"baked": baked, "removed_count": removed_count, "removed": state(writeback)}


case = util.arguments()[0]
util.emit(make_local(util.arguments()[1]) if case == "make-local" else inspect())
