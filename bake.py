"""Headless bake from a clone of the repository: blender -b scene.blend -P bake.py -- [options]

Runs the add-on's headless entry (addon/headless.py: its docstring, or `-- --help`, lists the options,
the exit statuses and what Ctrl-C does) with the repository's copy of the add-on, registered as the
package animated_radiosity in place of any installed copy. Imported (by the tests) it only defines.
"""
import importlib.util
import os

REPOSITORY = os.path.dirname(os.path.abspath(__file__))
ADDON_FOLDER = os.path.join(REPOSITORY, "addon")

# Loaded from its file, not as part of the package: the package is imported only once any installed
# copy is out of the way (load_addon).
_spec = importlib.util.spec_from_file_location("animated_radiosity_headless_entry",
                                               os.path.join(ADDON_FOLDER, "headless.py"))
headless = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(headless)


def load_addon(before_register=None):
    """Registers addon/ as the package animated_radiosity; before_register(module), when given, runs
    in between (tests use it to observe the operator)."""
    return headless.load_folder(ADDON_FOLDER, before_register)


def main(argv):
    """Returns on success; otherwise raises SystemExit with the exit status."""
    headless.exit_with(headless.run(argv, load_addon, prog="blender -b scene.blend -P bake.py --"))


if __name__ == "__main__":
    main(headless.arguments_after_separator())
