"""Installs a packaged add-on the way a user does, enables it, bakes the open file with the
installed copy and reports what it wrote and which shared library files the process maps.
Arguments: legacy|extension PACKAGE.zip [VALUES.npz]. The bake keeps the add-on's defaults (compact
storage among them), so what it wrote is read as the display shows it at the current frame: the
evaluated "radiosity" layer, reported under the name of that frame's attribute, radiosity_NNNN; with
VALUES.npz its values go there too, under OBJECT/radiosity_NNNN.

legacy installs the add-on zip (Preferences > Add-ons > Install), extension the 4.2+ extension
package into the local "user_default" repository (Get Extensions > Install from Disk). Run it with
the user folders pointed at an empty temporary folder (blender_run.isolated_user_folders)."""

import os
import sys

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

kind, package, *values_path = util.arguments()
if kind == "legacy":
    bpy.ops.preferences.addon_install(filepath=package)
    module_name = util.ADDON_PACKAGE
else:
    bpy.ops.extensions.package_install_files(filepath=package, repo="user_default", enable_on_install=False)
    module_name = "bl_ext.user_default." + util.ADDON_PACKAGE
addon_utils.enable(module_name, default_set=True)
module = sys.modules[module_name]

scene = bpy.context.scene
scene.animrad.tolerance = 0.05  # the Draft preset
outcome = bpy.ops.radiosity.bake()
objects, values = {}, {}
depsgraph = bpy.context.evaluated_depsgraph_get()
frame_attribute = "radiosity_%04d" % scene.frame_current
for obj in scene.objects:
    if obj.type == "MESH":
        shown = obj.evaluated_get(depsgraph).data.attributes.get("radiosity")
        objects[obj.name] = {
            "corners": len(obj.data.loops),
            "storage": "compact" if "radiosity_element" in obj.data.attributes else "per frame",
            "radiosity": {frame_attribute: util.summary(util.rgb_values(shown))} if shown is not None else {},
        }
        if shown is not None:
            values["%s/%s" % (obj.name, frame_attribute)] = np.array(util.rgb_values(shown), dtype=np.float32)
if values_path:
    np.savez(values_path[0], **values)
with open("/proc/self/maps") as maps:
    mapped = sorted({line.split()[-1] for line in maps if ".so" in line.rsplit("/", 1)[-1]})
util.emit({
    "enabled": module_name in bpy.context.preferences.addons,
    "package_folder": os.path.dirname(os.path.abspath(module.__file__)),
    "library": module.native.load_library()._name,
    "outcome": sorted(outcome),
    "objects": objects,
    "mapped": mapped,
})
