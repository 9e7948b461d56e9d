"""The packaged add-on as a user installs it: the add-on zip (CMake target addon_zip) and, where
Blender has extensions (4.2+), the extension package (target addon_extension) each install into
empty user folders, enable, and bake the Cornell fixture with the library they carry.

The packages are built in the build tree that holds $ANIMRAD_LIBRARY (else build/)."""

import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import blender_run
from test_bake_cornell import LIGHT_RADIANCE, MESHES

BUILD = Path(os.environ["ANIMRAD_LIBRARY"]).parent if os.environ.get("ANIMRAD_LIBRARY") else blender_run.REPO / "build"
PACKAGES = {"legacy": ("addon_zip", "animated_radiosity.zip"),
            "extension": ("addon_extension", "animated_radiosity_extension.zip")}


@pytest.fixture(scope="module")
def has_extensions():
    """Whether this Blender installs extensions (by feature: the extensions operators exist)."""
    process = blender_run.check(blender_run.blender(
        "--python-expr", "import bpy; print('EXTENSIONS', 'extensions' in dir(bpy.ops))"))
    return "EXTENSIONS True" in process.stdout


def build_package(kind):
    target, name = PACKAGES[kind]
    process = subprocess.run(["cmake", "--build", str(BUILD), "--target", target],
                             capture_output=True, text=True, timeout=blender_run.TIMEOUT_SECONDS)
    assert process.returncode == 0, blender_run.describe(process)
    return BUILD / name


@pytest.mark.parametrize("kind", sorted(PACKAGES))
def test_installed_package_enables_and_bakes(kind, has_extensions, tmp_path):
    if kind == "extension" and not has_extensions:
        pytest.skip("this Blender has no extensions (they came in 4.2): the add-on zip is its package")
    package = build_package(kind)
    user = tmp_path / "user"
    source = blender_run.copy_fixture("cornell", tmp_path)
    result = blender_run.run_script("install_and_bake", kind, package, blend=source,
                                    env=blender_run.isolated_user_folders(user))

    assert result["enabled"]
    installed = Path(result["package_folder"])
    assert installed.is_relative_to(user), f"{installed} is not the installed copy"
    assert Path(result["library"]) == installed / "lib" / "libanimrad.so"
    assert result["outcome"] == ["FINISHED"]
    for name in MESHES:
        mesh = result["objects"][name]
        # The add-on's default, compact storage, keeps a still (the Cornell room) every frame as it is.
        assert mesh["storage"] == "per frame", name
        values = mesh["radiosity"]["radiosity_0001"]
        assert values["count"] == mesh["corners"] and values["finite"], name
        assert max(values["max"]) > 0.0, f"{name} receives no light"
    light = result["objects"]["Light"]["radiosity"]["radiosity_0001"]
    assert light["max"] == pytest.approx(LIGHT_RADIANCE, rel=1e-4)


def test_headless_bake_beside_the_installed_zip(tmp_path):
    """README's headless command where the user has installed and enabled the zip: bake.py swaps the
    installed copy for the repository's. The installed copy's submodules used to stay in sys.modules,
    so the swap failed with an AttributeError, wrote nothing, and Blender still exited 0."""
    package = build_package("legacy")
    source = blender_run.copy_fixture("cornell", tmp_path)
    output = tmp_path / "baked.blend"
    enable_installed = ("import addon_utils, bpy; bpy.ops.preferences.addon_install(filepath=%r); "
                        "addon_utils.enable('animated_radiosity', default_set=True)" % str(package))
    process = blender_run.blender("--python-expr", enable_installed, "-P", blender_run.BAKE_SCRIPT, "--",
                                  "--output", output, *blender_run.DRAFT, blend=source,
                                  env=blender_run.isolated_user_folders(tmp_path / "user"))
    assert process.returncode == 0, blender_run.describe(process)
    assert output.exists(), blender_run.describe(process)
    assert "baked 1 frames" in process.stdout, blender_run.describe(process)
    assert f"using the add-on in {blender_run.REPO / 'addon'}" in process.stdout.splitlines()


# What every Linux Blender runs with (glibc's libraries, the loader, the C++ runtime): the package
# relies on the system's, a second copy in one process would break it.
# The library version the add-on requires (addon/native.py), which the package must carry.
EXPECTED_VERSION = tuple(int(part) for part in re.search(
    r"^EXPECTED_VERSION = \((\d+), (\d+)\)$", (blender_run.REPO / "addon" / "native.py").read_text(), re.M).groups())
RUNTIME = re.compile(r"^(ld-linux[-\w.]*|lib(c|m|dl|pthread|rt|stdc\+\+|gcc_s))\.so")
LOAD_AND_LIST = """
import ctypes, os, sys
library = ctypes.CDLL(sys.argv[1], mode=os.RTLD_LOCAL | os.RTLD_DEEPBIND)  # as addon/native.py
print(library.animrad_version())
print(*sorted({line.split()[-1] for line in open("/proc/self/maps") if ".so" in line.rsplit("/", 1)[-1]}))
"""


def dynamic_entries(path, tag):
    process = subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True, check=True)
    return re.findall(r"\(%s\)\s+[^\[]*\[([^\]]*)\]" % tag, process.stdout)


def test_package_carries_every_library_it_needs(tmp_path):
    with zipfile.ZipFile(build_package("legacy")) as archive:
        archive.extractall(tmp_path)
    carried_folder = tmp_path / "animated_radiosity" / "lib"
    carried = {path.name: path for path in carried_folder.iterdir()}
    assert {"libanimrad.so", "libtbb.so.12", "libgomp.so.1"} <= set(carried), sorted(carried)
    assert any(name.startswith("libembree") for name in carried), sorted(carried)
    for name, path in carried.items():
        missing = [needed for needed in dynamic_entries(path, "NEEDED")
                   if needed not in carried and not RUNTIME.match(needed)]
        assert not missing, f"{name} needs {missing}, which the package does not carry"
    assert dynamic_entries(carried["libanimrad.so"], "RPATH") == ["$ORIGIN"]

    # In a process that has none of them loaded (Blender on this machine links the system's Embree,
    # TBB and OpenMP runtime, which then serve the add-on too), the library loads the carried ones.
    process = subprocess.run([sys.executable, "-c", LOAD_AND_LIST, str(carried["libanimrad.so"])],
                             capture_output=True, text=True, timeout=60)
    assert process.returncode == 0, process.stderr
    version, mapped = process.stdout.splitlines()
    assert divmod(int(version) // 100, 100) == EXPECTED_VERSION  # the version the add-on checks for
    mapped = mapped.split()
    for name in carried:
        assert [path for path in mapped if os.path.basename(path) == name] == [str(carried[name])], name


def test_zip_holds_the_headless_entry():
    with zipfile.ZipFile(build_package("legacy")) as archive:
        assert "animated_radiosity/headless.py" in archive.namelist()


MODULES = {"legacy": "animated_radiosity", "extension": "bl_ext.user_default.animated_radiosity"}
INSTALL = {"legacy": "bpy.ops.preferences.addon_install(filepath=%r)",
           "extension": "bpy.ops.extensions.package_install_files(filepath=%r, repo='user_default', "
                        "enable_on_install=False)"}


@pytest.mark.parametrize("kind", sorted(PACKAGES))
@pytest.mark.parametrize("entry, enabled", [("script", False), ("script", True), ("expression", False)],
                         ids=["script-not-enabled", "script-enabled", "expression-not-enabled"])
def test_headless_entry_of_the_installed_package_bakes_with_the_installed_add_on(
        has_extensions, tmp_path, summary_of, kind, entry, enabled):
    """README's headless command for a user who has only the package: installed into the user
    folders (enabled in the saved preferences or not), run without --factory-startup so Blender
    starts as the user's does."""
    if kind == "extension" and not has_extensions:
        pytest.skip("this Blender has no extensions (they came in 4.2): the add-on zip is its package")
    user = tmp_path / "user"
    env = blender_run.isolated_user_folders(user)
    install = "import addon_utils, bpy; " + INSTALL[kind] % str(build_package(kind))
    if enabled:
        install += "; addon_utils.enable(%r, default_set=True); bpy.ops.wm.save_userpref()" % MODULES[kind]
    blender_run.check(blender_run.blender("--python-expr", install, env=env))
    entries = sorted(user.rglob("animated_radiosity/headless.py"))
    assert len(entries) == 1, entries
    installed = entries[0].parent
    source = blender_run.copy_fixture("cornell", tmp_path / "in")
    output = tmp_path / "baked.blend"
    run = (["-P", entries[0]] if entry == "script"
           else ["--python-expr", "import %s.headless as h; h.main()" % MODULES[kind]])
    process = blender_run.blender(*run, "--", "--output", output, *blender_run.DRAFT, *blender_run.PER_FRAME,
                                  blend=source, env=env, factory_startup=False)

    assert process.returncode == 0, blender_run.describe(process)
    lines = process.stdout.splitlines()
    assert f"using the add-on in {installed}" in lines, blender_run.describe(process)
    assert f"wrote {output}" in lines, blender_run.describe(process)
    for name, mesh in summary_of(output)["objects"].items():
        values = mesh["radiosity"]["radiosity_0001"]
        assert values["count"] == mesh["corners"] and max(values["max"]) > 0.0, name


def test_headless_bake_disables_an_enabled_extension_copy(tmp_path):
    """A 4.2+ extension's module is bl_ext.<repository>.animated_radiosity: bake.py must recognise it
    as a copy of the add-on and disable it before registering its own (emulated on any Blender)."""
    source = blender_run.copy_fixture("cornell", tmp_path)
    output = tmp_path / "baked.blend"
    report = ("import sys; print('EXTENSION_ENABLED', "
              "sys.modules['bl_ext.user_default.animated_radiosity'].__addon_enabled__)")
    process = blender_run.blender("-P", blender_run.SCRIPTS / "enable_as_extension.py", "-P", blender_run.BAKE_SCRIPT,
                                  "--python-expr", report, "--", "--output", output, *blender_run.DRAFT, blend=source)
    assert process.returncode == 0, blender_run.describe(process)
    assert "EXTENSION_ENABLED False" in process.stdout.splitlines(), blender_run.describe(process)
    assert output.exists()
