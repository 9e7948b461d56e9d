"""Headless bake, for render farms: bakes the open .blend and saves it, in place (Blender keeps its
.blend1 backup) or to --output.

With the add-on installed (Edit > Preferences > Add-ons > Install, enabled or not):

    blender -b scene.blend --python-expr "import animated_radiosity.headless as h; h.main()" -- --output baked.blend

(a 4.2+ extension's package is bl_ext.<repository>.animated_radiosity), or, for any installed copy:

    blender -b scene.blend -P <add-on folder>/headless.py -- --output baked.blend

(the extension's folder is extensions/<repository>/animated_radiosity in Blender's user folder).

From a clone of the repository, `-P bake.py` runs this with the repository's copy of the add-on.

A solve can also run elsewhere, on a cluster: `--export-scene scene.animrad --export-only` writes
the scene file, `mpirun -np N animrad scene.animrad --results results.bin` (or plain `animrad`)
solves it, and `--import-results results.bin` (same --frames) writes those results into the .blend
and saves it as a bake would.
`-- --help` lists the options. While it solves it prints "bake: 63 % (1,350 shots, residual
3.1e-02), about 40 s left" every few seconds, and "wrote FILE" for every file it writes.

Exit status:
    0    baked and saved (with --export-only: the scene file written)
    1    the bake failed: the scene cannot be baked, the library failed or a file cannot be written
         (the error names it; the .blend is saved only when that file is the --stats one)
    2    bad usage: an option's value, a destination that cannot be written, no saved .blend open;
         checked before any work, nothing was done
    3    stopped by Ctrl-C during the solve: the results so far were written and saved
    130  aborted by Ctrl-C (during the export or the write-back, or a second one during the solve):
         nothing was saved
Every failure prints one line "error: ..."; warnings are "warning: ..." lines on stderr.

Ctrl-C during the solve stops it at the end of the shot in progress and keeps the results so far
(they are written and saved, as after a bake that reached --max-shots); a second Ctrl-C aborts
without saving. Once the file is being saved, Ctrl-C no longer stops anything.

This module imports only the standard library and Blender's, and reaches the rest of the add-on
through the module that load_folder() or load_installed() returns, so bake.py can run it from the
repository before any copy of the add-on is imported.
"""
import argparse
import contextlib
import importlib
import importlib.util
import io
import json
import os
import signal
import sys
import time
import traceback

import bpy

ADDON_NAME = "animated_radiosity"
PROGRESS_INTERVAL_SECONDS = 5.0

EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_STOPPED = 3
EXIT_ABORTED = 130  # 128 + SIGINT, the shell's status for a program ended by Ctrl-C


class UsageError(Exception):
    """The command cannot be carried out as given (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _count(minimum):
    def parse(text):
        value = int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError("must be at least %d, not %s" % (minimum, text))
        return value
    parse.__name__ = "integer"  # argparse names the type in "invalid integer value"
    return parse


def _tolerance(text):
    value = float(text)
    if not 0.0 <= value < 1.0:  # also refuses nan
        raise argparse.ArgumentTypeError("must lie in [0, 1), not %s" % text)
    return value


_tolerance.__name__ = "number"


def _storage_bound(text):
    value = float(text)
    if not 0.0 <= value <= 0.1:  # also refuses nan
        raise argparse.ArgumentTypeError("must lie in [0, 0.1], not %s" % text)
    return value


_storage_bound.__name__ = "number"


def _frame_range(text):
    try:
        start, end = (int(part) for part in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError("takes A:B (two integers), not %r" % text) from None
    return start, end


def parse_arguments(argv, prog):
    parser = _Parser(
        prog=prog, description="Bake animated radiosity into per-frame color attributes (radiosity_NNNN).",
        epilog="Ctrl-C during the solve stops it and saves the results so far; a second one aborts without "
               "saving. Exit status: 0 baked and saved, 1 the bake failed, 2 bad usage (nothing done), 3 stopped "
               "by Ctrl-C with the results so far saved, 130 aborted by Ctrl-C (nothing saved).")
    parser.add_argument("--output", metavar="OUT.blend", help="save here; the input file is never written")
    parser.add_argument("--frames", type=_frame_range, metavar="A:B",
                        help="frame range, inclusive (default: the scene's)")
    parser.add_argument("--tolerance", type=_tolerance, metavar="T",
                        help="stop when at most T of the light is left unshot, 0 <= T < 1 (default: the scene's; "
                             "the Draft, Medium and Final presets are 0.05, 0.02, 0.005)")
    parser.add_argument("--max-shots", type=_count(0), metavar="N", help="stop after N shots (0: no limit)")
    parser.add_argument("--samples", type=_count(1), metavar="K", help="visibility rays per receiver and shooter")
    parser.add_argument("--mode", choices=("simultaneous", "per-frame"), help="solver mode")
    parser.add_argument("--threads", type=_count(0), metavar="N", help="worker threads (0: all cores)")
    parser.add_argument("--ambient", action=argparse.BooleanOptionalAction, default=None,
                        help="add the ambient term, an estimate of the light not yet shot (default: the scene's "
                             "setting, on unless changed)")
    parser.add_argument("--stats", metavar="FILE.json", help="write timings, shot counts and the history")
    parser.add_argument("--export-scene", metavar="FILE", help="also write the scene file for the animrad CLI")
    parser.add_argument("--export-only", action="store_true", help="with --export-scene: do not bake or save")
    parser.add_argument("--import-results", metavar="RESULTS.bin",
                        help="write the results of a solve done elsewhere instead of solving: what `animrad SCENE "
                             "--results RESULTS.bin` wrote for the scene file --export-scene wrote from this .blend "
                             "with the same --frames (on a cluster: mpirun -np N animrad ...)")
    parser.add_argument("--no-viewing", action="store_true",
                        help="leave Solid mode as it is (by default the file's current screen and Workbench "
                             "renders show the bake in Solid mode; the materials show it either way)")
    parser.add_argument("--storage-bound", type=_storage_bound, metavar="B",
                        help="compact storage: a few images per object with a weight per frame, and per frame only "
                             "what they cannot hold, within B of the light's level in every frame (0.002 is 0.2 %%); "
                             "0 stores every frame's light as it is, one attribute a frame (default: the scene's "
                             "Compact Storage and Storage Error, on and 0.2 %% unless changed)")
    parser.add_argument("--material-override", action="store_true",
                        help="make the view layer render the baked light alone (a material override)")
    arguments = parser.parse_args(argv)
    if arguments.import_results:
        solver_options = [option for option, value in (
            ("--tolerance", arguments.tolerance), ("--max-shots", arguments.max_shots),
            ("--samples", arguments.samples), ("--mode", arguments.mode), ("--threads", arguments.threads),
            ("--ambient/--no-ambient", arguments.ambient), ("--export-scene", arguments.export_scene))
            if value is not None]
        if solver_options:
            raise UsageError("--import-results: the solve was done by animrad, so %s belong%s on its command line, "
                             "not here" % (", ".join(solver_options), "s" if len(solver_options) == 1 else ""))
        if not os.path.isfile(arguments.import_results):
            raise UsageError("--import-results: %s is not a file" % os.path.abspath(arguments.import_results))
    if arguments.export_only and not arguments.export_scene:
        raise UsageError("--export-only needs --export-scene")
    if arguments.export_only and arguments.output:
        raise UsageError("--output: nothing is saved with --export-only")
    return arguments


def check_against_library(arguments, addon):
    """The options bounded by the library's limits and by the attribute names' four digits."""
    limits = addon.native.limits()
    for option, value, key in (("--threads", arguments.threads, "max_threads"),
                               ("--samples", arguments.samples, "max_samples")):
        if value is not None and value > limits[key]:
            raise UsageError("argument %s: at most %d, not %d" % (option, limits[key], value))
    problem = arguments.frames and addon.bake_job.frame_range_problem(*arguments.frames)
    if problem:
        raise UsageError("argument --frames: " + problem)


def check_destination(option, path):
    """A file the run will write must be creatable before any work is done (a bake lost at the end is
    the worst case): not a folder, in an existing folder that takes new files (the temporary file,
    Blender's .blend1)."""
    path = os.path.abspath(path)
    if os.path.isdir(path):
        raise UsageError("%s: %s is a folder; name the file to write" % (option, path))
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        raise UsageError("%s: cannot write %s: the folder %s does not exist" % (option, path, folder))
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError("%s: cannot write %s: the folder %s is not writable" % (option, path, folder))


def check_destinations(arguments):
    if not arguments.export_only:
        check_destination("--output" if arguments.output else "the open file", arguments.output or bpy.data.filepath)
    for option, path in (("--stats", arguments.stats), ("--export-scene", arguments.export_scene)):
        if path:
            check_destination(option, path)


def _is_copy(module_name):
    """The legacy add-on's module, or a 4.2+ extension's: bl_ext.<repository>.animated_radiosity."""
    parts = module_name.split(".")
    return parts == [ADDON_NAME] or (len(parts) == 3 and parts[0] == "bl_ext" and parts[2] == ADDON_NAME)


def _is_enabled(module):
    return getattr(module, "__addon_enabled__", False)  # what addon_utils.enable() sets


def _disable_copies(keep=None):
    """Disables every enabled copy of the add-on but keep (two copies would register the same
    classes): those the preferences list, and those enabled without being saved there."""
    import addon_utils
    names = set(bpy.context.preferences.addons.keys())
    names.update(name for name, module in list(sys.modules.items()) if _is_enabled(module))
    for name in sorted(name for name in names if _is_copy(name) and name != keep):
        addon_utils.disable(name)


def load_folder(folder, before_register=None):
    """Imports the add-on in folder as the package animated_radiosity (so its relative imports work)
    and registers it, in place of any enabled copy; before_register(module), when given, runs in
    between (tests use it to observe the operator)."""
    _disable_copies()
    # A disabled copy's submodules stay in sys.modules, and `from . import x` in this copy would
    # take them without binding them to this package.
    for name in [name for name in sys.modules if name == ADDON_NAME or name.startswith(ADDON_NAME + ".")]:
        del sys.modules[name]
    spec = importlib.util.spec_from_file_location(ADDON_NAME, os.path.join(folder, "__init__.py"),
                                                  submodule_search_locations=[folder])
    module = importlib.util.module_from_spec(spec)
    sys.modules[ADDON_NAME] = module
    spec.loader.exec_module(module)
    if before_register:
        before_register(module)
    module.register()
    return module


def _same_folder(module, folder):
    return os.path.realpath(os.path.dirname(module.__file__)) == os.path.realpath(folder)


def load_installed(folder):
    """The installed add-on in folder, registered: as Blender knows it (the legacy add-on or an
    extension, enabled or not) and in place of any other enabled copy; a folder Blender does not list
    is loaded like the repository's (load_folder)."""
    import addon_utils
    name = next((module.__name__ for module in addon_utils.modules() if _same_folder(module, folder)), None)
    loaded = sys.modules.get(name) if name else None
    if name is None or (loaded is not None and not _same_folder(loaded, folder)):
        return load_folder(folder)
    _disable_copies(keep=name)
    if _is_enabled(loaded):
        return loaded
    module = importlib.import_module(name)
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


class CtrlC:
    """Handles SIGINT while installed (a with block) as the module docstring says: the solve's job,
    while set, is stopped by the first Ctrl-C; otherwise Ctrl-C raises KeyboardInterrupt, until
    saving starts (from then on an abort could no longer say truly that nothing was saved). The
    handler runs on the main thread between Python statements: during the solve, at the next
    shot's progress call. It may run inside a print() (a write interrupted by the signal), so it
    never prints: a second print there raises "reentrant call" and would fail the bake."""

    def __init__(self):
        self.solving = None   # the BakeJob whose solve() is running
        self.saving = False
        self._previous = None

    def __enter__(self):
        self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *_exception):
        # None: the previous handler was not Python's (Blender's own), which cannot be put back.
        signal.signal(signal.SIGINT, self._previous if self._previous is not None else signal.SIG_DFL)

    def _handle(self, _signal_number, _frame):
        if self.saving:
            os.write(sys.stderr.fileno(), b"bake: Ctrl-C: the file is being saved; the bake ends once it is written\n")
        elif self.solving is not None and not self.solving.stopped:
            self.solving.stop()  # bake() says so once the solve has returned
        else:
            raise KeyboardInterrupt


def _blender_message(error):
    """A Blender operator's error without its "Error: " prefix, on one line."""
    return " ".join(str(error).replace("Error: ", "").split())


def save(output):
    """Saves in place (Blender keeps the previous file as .blend1) or to output, through a temporary
    file renamed over it; returns the path written. When the save fails, the previous file is intact
    and no temporary file is left behind (Blender writes "<file>@" first and may leave it when a write
    fails)."""
    target = os.path.abspath(output) if output is not None else bpy.data.filepath
    temporary = os.path.join(os.path.dirname(target), ".%s.%d.tmp.blend" % (os.path.basename(target), os.getpid()))
    leftovers = [target + "@"] if output is None else [temporary, temporary + "@"]
    leftovers = [path for path in leftovers if not os.path.exists(path)]  # never remove what was there
    try:
        if output is None:
            bpy.ops.wm.save_mainfile()
        else:
            # Blender reports 'Info: Saved "<file>"' on sys.stdout: name the target, not the temporary file.
            with contextlib.redirect_stdout(io.StringIO()) as reports:
                bpy.ops.wm.save_as_mainfile(filepath=temporary, copy=True)
            os.replace(temporary, target)
            print(reports.getvalue().replace(os.path.basename(temporary), os.path.basename(target)), end="")
    except RuntimeError as error:  # Blender's message names its own temporary file: name the target
        message = _blender_message(error).replace(temporary + "@", target).replace(target + "@", target)
        raise OSError("cannot save %s: %s" % (target, message.replace(temporary, target))) from None
    except OSError as error:
        raise OSError("cannot save %s: %s" % (target, error.strerror or error)) from None
    finally:
        for path in leftovers:
            if os.path.lexists(path):
                os.remove(path)
    return target


def _overrides(arguments):
    overrides = {
        "tolerance": arguments.tolerance, "max_shots": arguments.max_shots, "samples": arguments.samples,
        "mode": arguments.mode.upper().replace("-", "_") if arguments.mode else None,
        "threads": arguments.threads, "ambient": arguments.ambient,
        "export_scene_path": os.path.abspath(arguments.export_scene) if arguments.export_scene else None,
        "export_only": arguments.export_only, "setup_viewing": False if arguments.no_viewing else None,
        "material_override": True if arguments.material_override else None,
        "storage_bound": arguments.storage_bound,
        "import_results_path": os.path.abspath(arguments.import_results) if arguments.import_results else None,
    }
    if arguments.frames:
        overrides["frame_start"], overrides["frame_end"] = arguments.frames
    return overrides


def bake(arguments, addon, ctrl_c):
    """Exports, solves, writes back and saves; returns the exit status (0, or 3 when Ctrl-C stopped the solve)."""
    printer = ProgressPrinter()
    job = addon.bake_job.BakeJob(bpy.context, addon.bake_job.settings_from_scene(
        bpy.context.scene, **_overrides(arguments)), printer)
    report = job.report
    try:
        job.export()
        if arguments.export_scene:
            print("wrote %s" % os.path.abspath(arguments.export_scene), flush=True)
        if arguments.import_results:
            job.import_results()
            print("read %s" % os.path.abspath(arguments.import_results), flush=True)
        elif not arguments.export_only:
            ctrl_c.solving = job
            try:
                job.solve()
            finally:
                ctrl_c.solving = None
            printer.finish()
            if report.stopped:
                print("bake: Ctrl-C: stopped after %d shots; writing and saving the results so far (Ctrl-C again "
                      "aborts without saving)" % report.shots, flush=True)
        if not arguments.export_only:
            job.write_back()
        for message in report.warnings:
            print("warning: %s" % message, file=sys.stderr)
        if not arguments.export_only:
            started = time.perf_counter()
            ctrl_c.saving = True
            written = save(arguments.output)
            report.write_seconds += time.perf_counter() - started
            print("wrote %s" % written, flush=True)
    finally:
        job.close()
    if arguments.stats:
        with open(arguments.stats, "w", encoding="utf-8") as stats_file:
            json.dump(report.to_dict(), stats_file)
        print("wrote %s" % os.path.abspath(arguments.stats), flush=True)
    if arguments.export_only:
        return 0
    if arguments.import_results:
        print("imported %d frames; export %.2f s, write %.2f s" % (report.frames, report.export_seconds,
                                                                 report.write_seconds), flush=True)
        return 0
    print("baked %d frames: %d shots, %d rays, residual %.3g; export %.2f s, solve %.2f s, write %.2f s"
          % (report.frames, report.shots, report.rays, report.residual, report.export_seconds,
             report.solve_seconds, report.write_seconds), flush=True)
    if report.stopped:
        print("stopped by Ctrl-C after %d shots, residual %.3g: %s holds the results so far"
              % (report.shots, report.residual, written), flush=True)
        return EXIT_STOPPED
    return 0


def _fail(status, message):
    """One "error:" line; a message listing several problems continues with one indented line each."""
    first, *more = [" ".join(line.split()) for line in str(message).splitlines()] or [""]
    print("\n  ".join(["error: " + first] + more), file=sys.stderr, flush=True)
    return status


def run(argv, load_addon, prog):
    """The headless bake with argv (the arguments after "--"); load_addon() registers the add-on and
    returns its package. Returns the exit status; prints "error: ..." for any but 0 and 3."""
    try:
        arguments = parse_arguments(argv, prog)
        if not bpy.data.filepath:
            raise UsageError("open a saved .blend file: blender -b scene.blend ... -- [options]")
        check_destinations(arguments)
    except UsageError as error:
        return _fail(EXIT_USAGE, error)
    addon = None
    with CtrlC() as ctrl_c:
        try:
            addon = load_addon()
            print("using the add-on in %s" % os.path.dirname(os.path.abspath(addon.__file__)), flush=True)
            check_against_library(arguments, addon)
            return bake(arguments, addon, ctrl_c)
        except UsageError as error:
            return _fail(EXIT_USAGE, error)
        except KeyboardInterrupt:
            return _fail(EXIT_ABORTED, "aborted by Ctrl-C: nothing was saved")
        except (OSError, RuntimeError) as error:  # RuntimeError: a Blender operator failed (e.g. cannot save)
            return _fail(EXIT_FAILED, error)
        except Exception as error:
            if addon is not None and isinstance(error, addon.scene_data.BakeError):
                return _fail(EXIT_FAILED, error)
            traceback.print_exc()
            return _fail(EXIT_FAILED, "the bake failed unexpectedly (traceback above)")


def arguments_after_separator():
    """Blender passes the arguments after "--" through untouched."""
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def exit_with(status):
    """Ends Blender with status when it is not 0 (SystemExit is what Blender ends with its status:
    any other exception would end it with 0). On success the script returns and Blender quits as usual."""
    if status != 0:
        raise SystemExit(status)


def main(argv=None):
    """Bakes with the installed add-on that holds this file; argv defaults to the arguments after "--"."""
    folder = os.path.dirname(os.path.abspath(__file__))
    exit_with(run(arguments_after_separator() if argv is None else argv, lambda: load_installed(folder),
                  prog="blender -b scene.blend -P %s --" % os.path.join(folder, "headless.py")))


if __name__ == "__main__":  # blender -b scene.blend -P <add-on folder>/headless.py -- ...
    main()
