"""Headless bake: blender -b scene.blend -P bake.py -- [options]   (--help lists them)

Registers the add-on straight from this repository (addon/ as package animated_radiosity), bakes
the open file and saves it: in place (Blender keeps its .blend1 backup) or to --output. While it
solves it prints "bake: 63 % (1,350 shots, residual 3.1e-02), about 40 s left" every few seconds.
Exit status 0 on success, 1 with a one-line "error: ..." on failure.
"""
import argparse
import importlib.util
import json
import os
import sys
import time
import traceback

import bpy

REPOSITORY = os.path.dirname(os.path.abspath(__file__))
PACKAGE = "animated_radiosity"
PROGRESS_INTERVAL_SECONDS = 5.0


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        prog="blender -b scene.blend -P bake.py --",
        description="Bake animated radiosity into per-frame color attributes (radiosity_NNNN).")
    parser.add_argument("--output", metavar="OUT.blend", help="save here; the input file is never written")
    parser.add_argument("--frames", metavar="A:B", help="frame range, inclusive (default: the scene's)")
    parser.add_argument("--tolerance", type=float, metavar="T",
                        help="stop when at most T of the light is left unshot (default: the scene's; "
                             "the Draft, Medium and Final presets are 0.05, 0.02, 0.005)")
    parser.add_argument("--max-shots", type=int, metavar="N", help="stop after N shots")
    parser.add_argument("--samples", type=int, metavar="K", help="visibility rays per receiver and shooter")
    parser.add_argument("--mode", choices=("simultaneous", "per-frame"), help="solver mode")
    parser.add_argument("--threads", type=int, metavar="N", help="worker threads (0: all cores)")
    parser.add_argument("--ambient", action=argparse.BooleanOptionalAction, default=None,
                        help="add the ambient term, an estimate of the light not yet shot (default: the scene's "
                             "setting, on unless changed)")
    parser.add_argument("--stats", metavar="FILE.json", help="write timings, shot counts and the history")
    parser.add_argument("--export-scene", metavar="FILE", help="also write the scene file for the animrad CLI")
    parser.add_argument("--export-only", action="store_true", help="with --export-scene: do not bake or save")
    parser.add_argument("--no-viewing", action="store_true",
                        help="leave Solid mode as it is (by default the file's current screen and Workbench "
                             "renders show the bake in Solid mode; the materials show it either way)")
    parser.add_argument("--material-override", action="store_true",
                        help="make the view layer render the baked light alone (a material override)")
    arguments = parser.parse_args(argv)
    if arguments.export_only and not arguments.export_scene:
        parser.error("--export-only needs --export-scene")
    return arguments


def frame_range(text):
    try:
        start, end = (int(part) for part in text.split(":"))
    except ValueError:
        raise SystemExit("error: --frames takes A:B (two integers), not %r" % text) from None
    return start, end


def load_addon(before_register=None):
    """Imports addon/ as the package animated_radiosity (so its relative imports work) and registers it;
    before_register(module), when given, runs in between (tests use it to observe the operator)."""
    import addon_utils
    if PACKAGE in bpy.context.preferences.addons:  # an installed copy would clash with this one
        addon_utils.disable(PACKAGE)
    # Its submodules stay in sys.modules after disabling, and `from . import x` in this copy would
    # take them without binding them to this package.
    for name in [name for name in sys.modules if name == PACKAGE or name.startswith(PACKAGE + ".")]:
        del sys.modules[name]
    addon_dir = os.path.join(REPOSITORY, "addon")
    spec = importlib.util.spec_from_file_location(PACKAGE, os.path.join(addon_dir, "__init__.py"),
                                                  submodule_search_locations=[addon_dir])
    module = importlib.util.module_from_spec(spec)
    sys.modules[PACKAGE] = module
    spec.loader.exec_module(module)
    if before_register:
        before_register(module)
    module.register()
    return module


class ProgressPrinter:
    """Prints the solve's progress: at the first shot (the export is over), then at most every
    PROGRESS_INTERVAL_SECONDS, and once more by finish(). The library calls it on the thread that
    runs the solve, here the main one, so it may print."""

    def __init__(self):
        self._progress = None
        self._printed_at = None

    def __call__(self, progress):
        self._progress = progress
        now = time.monotonic()
        if self._printed_at is None or now - self._printed_at >= PROGRESS_INTERVAL_SECONDS:
            self._printed_at = now
            print("bake: " + progress.log_line(), flush=True)

    def finish(self):
        if self._progress is not None:
            print("bake: " + self._progress.log_line(final=True), flush=True)


def _blender_message(error):
    """A Blender operator's error without its "Error: " prefix, on one line."""
    return " ".join(str(error).replace("Error: ", "").split())


def save(output):
    """Saves in place (Blender keeps the previous file as .blend1) or to output, through a temporary
    file renamed over it. When the save fails, the previous file is intact and no temporary file is
    left behind (Blender writes "<file>@" first and may leave it when a write fails)."""
    target = os.path.abspath(output) if output is not None else bpy.data.filepath
    temporary = os.path.join(os.path.dirname(target), ".%s.%d.tmp.blend" % (os.path.basename(target), os.getpid()))
    leftovers = [target + "@"] if output is None else [temporary, temporary + "@"]
    leftovers = [path for path in leftovers if not os.path.exists(path)]  # never remove what was there
    try:
        if output is None:
            bpy.ops.wm.save_mainfile()
        else:
            bpy.ops.wm.save_as_mainfile(filepath=temporary, copy=True)
            os.replace(temporary, target)
    except RuntimeError as error:  # Blender's message names its own temporary file: name the target
        message = _blender_message(error).replace(temporary + "@", target).replace(target + "@", target)
        raise OSError("cannot save %s: %s" % (target, message.replace(temporary, target))) from None
    except OSError as error:
        raise OSError("cannot save %s: %s" % (target, error.strerror or error)) from None
    finally:
        for path in leftovers:
            if os.path.lexists(path):
                os.remove(path)


def check_writable(output):
    """Refuses before baking when the file cannot be saved where it goes (a bake lost at the end is
    the worst case): its folder must exist and take new files (the temporary file, Blender's .blend1)."""
    folder = os.path.dirname(os.path.abspath(output) if output is not None else bpy.data.filepath)
    if not os.path.isdir(folder):
        raise SystemExit("error: cannot save to %s: the folder does not exist" % folder)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise SystemExit("error: cannot save to %s: the folder is not writable" % folder)


def main(argv):
    arguments = parse_arguments(argv)
    if not bpy.data.filepath:
        raise SystemExit("error: open a saved .blend file: blender -b scene.blend -P bake.py -- ...")
    if not arguments.export_only:
        check_writable(arguments.output)
    addon = load_addon()
    overrides = {
        "tolerance": arguments.tolerance, "max_shots": arguments.max_shots, "samples": arguments.samples,
        "mode": arguments.mode.upper().replace("-", "_") if arguments.mode else None,
        "threads": arguments.threads, "ambient": arguments.ambient,
        "export_scene_path": os.path.abspath(arguments.export_scene) if arguments.export_scene else None,
        "export_only": arguments.export_only, "setup_viewing": False if arguments.no_viewing else None,
        "material_override": True if arguments.material_override else None,
    }
    if arguments.frames:
        overrides["frame_start"], overrides["frame_end"] = frame_range(arguments.frames)
    printer = ProgressPrinter()
    try:
        report = addon.bake_job.run_bake(bpy.context, printer, **overrides)
        printer.finish()
        for message in report.warnings:
            print("warning: %s" % message, file=sys.stderr)
        if not arguments.export_only:
            started = time.perf_counter()
            save(arguments.output)
            report.write_seconds += time.perf_counter() - started
    except addon.scene_data.BakeError as error:
        raise SystemExit("error: %s" % error) from None
    except (OSError, RuntimeError) as error:  # RuntimeError: a Blender operator failed (e.g. cannot save)
        raise SystemExit("error: %s" % str(error).strip().replace("\n", " ")) from None
    if arguments.stats:
        with open(arguments.stats, "w", encoding="utf-8") as stats_file:
            json.dump(report.to_dict(), stats_file)
    if not arguments.export_only:
        print("baked %d frames: %d shots, %d rays, residual %.3g; export %.2f s, solve %.2f s, write %.2f s"
              % (report.frames, report.shots, report.rays, report.residual, report.export_seconds,
                 report.solve_seconds, report.write_seconds))


# Blender passes the arguments after "--" through untouched; SystemExit ends Blender with its status
# (a message string: printed to stderr, status 1), while any other exception would end it with 0,
# so a render farm would count a failed bake as done. Imported (by the tests) it only defines.
if __name__ == "__main__":
    try:
        main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
    except Exception:
        traceback.print_exc()
        raise SystemExit("error: the bake failed unexpectedly (traceback above)") from None
