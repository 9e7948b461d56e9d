"""Runs Blender headless for the tests: inspection scripts, the repository's bake.py, renders.

Every run is `blender -b --factory-startup --python-exit-code 1 [FILE] -P SCRIPT -- ARGS`, so user
preferences and installed add-ons never leak in (but for the tests that start Blender as a user's
starts, from user folders of their own). The environment is inherited: ANIMRAD_LIBRARY, when set,
tells the add-on which libanimrad to load (otherwise it finds build/libanimrad.so).
Inspection scripts print one line `RESULT {json}` that run_script() parses.
"""

import functools
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "blend_fixtures"
SCRIPTS = Path(__file__).resolve().parent / "scripts"
BAKE_SCRIPT = REPO / "bake.py"
BLENDER = os.environ.get("BLENDER", "blender")
XVFB_RUN = shutil.which("xvfb-run")  # Eevee and Workbench renders need an OpenGL context, even with -b
TIMEOUT_SECONDS = 900
RESULT_PREFIX = "RESULT "
# Bake options for checks that do not depend on convergence (keeps the suite fast), and for the
# moving emitter, whose mirror-symmetry check needs a closer answer.
DRAFT = ("--tolerance", "0.05", "--samples", "8")
MOVING_EMITTER = ("--tolerance", "0.01", "--samples", "8")
PER_FRAME = ("--storage-bound", "0")  # every frame's light as it is, one attribute a frame


@functools.lru_cache(maxsize=None)
def blender_release():
    """The release the tests run, as `blender --version` names it ("3.4.1")."""
    output = subprocess.run([BLENDER, "-b", "--factory-startup", "--version"], capture_output=True, text=True,
                            timeout=TIMEOUT_SECONDS).stdout
    return output.split("Blender ", 1)[1].split()[0]


def blender_version():
    """(major, minor) of the Blender the tests run."""
    major, minor = blender_release().split(".")[:2]
    return int(major), int(minor)


def blender(*arguments, blend=None, timeout=TIMEOUT_SECONDS, env=None, factory_startup=True, gl=False):
    """Runs Blender in the background and returns the CompletedProcess (text output, not checked);
    env, when given, replaces the inherited environment; factory_startup=False loads the user's
    preferences and the add-ons they enable, as a user's Blender does; gl runs it on a virtual
    display (xvfb-run)."""
    command = ([XVFB_RUN, "-a"] if gl else []) + [BLENDER, "-b", *(["--factory-startup"] if factory_startup else []),
                                                  "--python-exit-code", "1"]
    if blend is not None:
        command.append(str(blend))
    command.extend(str(argument) for argument in arguments)
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)


def describe(process):
    """The command and its output, for assertion messages."""
    return (f"command: {' '.join(process.args)}\nexit status: {process.returncode}\n"
            f"--- stdout ---\n{process.stdout[-6000:]}\n--- stderr ---\n{process.stderr[-6000:]}")


def check(process):
    assert process.returncode == 0, describe(process)
    return process


def run_script(script, *arguments, blend=None, env=None, gl=False):
    """Runs tests/blender/scripts/<script>.py inside Blender and returns its RESULT json."""
    process = check(blender("-P", SCRIPTS / f"{script}.py", "--", *arguments, blend=blend, env=env, gl=gl))
    results = [line[len(RESULT_PREFIX):] for line in process.stdout.splitlines()
               if line.startswith(RESULT_PREFIX)]
    assert len(results) == 1, f"expected one {RESULT_PREFIX!r} line\n" + describe(process)
    return json.loads(results[0])


def bake(blend, *arguments):
    """Runs bake.py on blend with the given options; returns the CompletedProcess (not checked).
    Stores every frame as it is (PER_FRAME) unless the options give a --storage-bound: most tests
    read the light of each frame from its attribute, radiosity_NNNN; compact storage, the default,
    is held to what every frame as it is shows by tests/blender/test_compact_storage.py."""
    storage = () if "--storage-bound" in map(str, arguments) else PER_FRAME
    return blender("-P", BAKE_SCRIPT, "--", *arguments, *storage, blend=blend)


def error_lines(process):
    return [line for line in (process.stdout + process.stderr).splitlines() if line.startswith("error:")]


def check_refused(process, *needles):
    """A refused bake: non-zero exit, no traceback, one `error:` line holding every needle."""
    assert process.returncode != 0, describe(process)
    errors = error_lines(process)
    assert len(errors) == 1, describe(process)
    for needle in needles:
        assert needle in errors[0], errors[0]
    assert "Traceback" not in process.stderr, describe(process)


def check_untouched(source, digest):
    """The input .blend is byte for byte what it was, and nothing was written next to it."""
    assert file_digest(source) == digest
    assert sorted(os.listdir(Path(source).parent)) == [Path(source).name], "files left next to the input"


def file_digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def build_folder():
    """Where the library under test was built (ANIMRAD_LIBRARY's folder, else build/): its CLI and
    C test programs are beside it."""
    library = os.environ.get("ANIMRAD_LIBRARY")
    return Path(library).parent if library else REPO / "build"


def copy_fixture(name, folder):
    """A copy of blend_fixtures/<name>.blend in folder: tests never bake the committed files."""
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copy(FIXTURES / f"{name}.blend", folder / f"{name}.blend"))


def user_folders(folder):
    """The variables that put Blender's user folders (preferences, recent files, scripts,
    extensions) in folder: a windowed session writes there, not into the machine's config."""
    return {f"BLENDER_USER_{kind}": str(Path(folder) / kind.lower())
            for kind in ("CONFIG", "SCRIPTS", "EXTENSIONS", "DATAFILES")}


def returning_user_folders(folder):
    """user_folders() holding the preferences that Blender saves on its first run, as a machine where
    Blender has run before has them. Without them Blender 4.x opens its first-run Quick Setup over
    the window even with --factory-startup, and that popup takes every key until it is dismissed:
    in a fresh Debian 13 chroot, keys simulated for the 3D view reached no editor."""
    variables = user_folders(folder)
    config = Path(variables["BLENDER_USER_CONFIG"])
    config.mkdir(parents=True, exist_ok=True)  # 3.4 saves nothing into a folder it would have to create
    check(blender("--python-expr", "import bpy; bpy.ops.wm.save_userpref()", factory_startup=False,
                  env=dict(os.environ, **variables)))
    assert (config / "userpref.blend").is_file(), f"Blender saved no preferences into {config}"
    return variables


def isolated_user_folders(folder):
    """The environment with Blender's user folders in an empty folder, so installing an add-on
    touches neither the machine's Blender nor other tests, and without ANIMRAD_LIBRARY, so an
    installed add-on loads the library it carries."""
    env = {key: value for key, value in os.environ.items() if key != "ANIMRAD_LIBRARY"}
    env.update(user_folders(folder))
    return env
