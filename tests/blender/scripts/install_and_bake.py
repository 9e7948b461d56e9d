"""Installs a packaged add-on the way a user does, enables it, bakes the open file with the
installed copy and reports what it wrote and which shared library files the process maps.
Arguments: legacy|extension PACKAGE.zip [VALUES.npz]; with VALUES.npz, every radiosity attribute's
values go there too, under OBJECT/ATTRIBUTE.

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
for obj in scene.objects:
    if obj.type == "MESH":
        mesh = obj.data
        objects[obj.name] = {
            "corners": len(mesh.loops),
            "radiosity": {name: util.summary(util.rgb_values(mesh.attributes[name]))
                          for name in util.radiosity_attributes(mesh)},
        }
        values.update({"%s/%s" % (obj.name, name): np.array(util.rgb_values(mesh.attributes[name]), dtype=np.float32)
                       for name in util.radiosity_attributes(mesh)})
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
