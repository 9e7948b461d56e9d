"""Registers the repository's addon/ as Blender 4.2+ would an enabled extension of the local
repository: the package bl_ext.user_default.animated_radiosity, marked enabled as addon_utils.enable
leaves it. Lets Blender 3.x check that the headless entry recognises an extension's copy."""

import importlib.util
import os
import sys
import types

NAME = "bl_ext.user_default.animated_radiosity"
repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
folder = os.path.join(repository, "addon")
for parent in ("bl_ext", "bl_ext.user_default"):
    package = types.ModuleType(parent)
    package.__path__ = []
    sys.modules[parent] = package
spec = importlib.util.spec_from_file_location(NAME, os.path.join(folder, "__init__.py"),
                                              submodule_search_locations=[folder])
module = importlib.util.module_from_spec(spec)
sys.modules[NAME] = module
spec.loader.exec_module(module)
module.register()
module.__addon_enabled__ = True
