"""The ctypes mirrors of addon/native.py against the C structs they mirror, and the add-on's refusal
of a library of another version or layout. Runs without Blender: native.py needs only ctypes and
numpy (its package's __init__ imports bpy, so the package is set up here without running it)."""

import ctypes
import importlib
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import blender_run

ADDON = blender_run.REPO / "addon"


@pytest.fixture()
def native(monkeypatch):
    """A fresh addon/native.py (nothing cached between tests), loading the library under test."""
    monkeypatch.setenv("ANIMRAD_LIBRARY", str(blender_run.build_folder() / "libanimrad.so"))
    package = "animrad_addon_under_test"
    spec = importlib.util.spec_from_file_location(package, ADDON / "__init__.py",
                                                  submodule_search_locations=[str(ADDON)])
    monkeypatch.setitem(sys.modules, package, importlib.util.module_from_spec(spec))
    for name in [m for m in sys.modules if m.startswith(package + ".")]:
        monkeypatch.delitem(sys.modules, name)
    return importlib.import_module(package + ".native")


def c_layout():
    program = blender_run.build_folder() / "abi_layout"
    assert program.exists(), f"{program} is missing: build the C tests (cmake --build)"
    return json.loads(subprocess.run([str(program)], check=True, capture_output=True, text=True).stdout)


def test_mirrors_match_the_c_structs(native):
    layout = c_layout()
    assert sorted(layout) == sorted(native.STRUCTS), "a struct is mirrored on one side only"
    for name, (structure, _) in native.STRUCTS.items():
        fields = {field: getattr(structure, field).offset for field, _ in structure._fields_}
        assert fields == layout[name]["fields"], name
        assert ctypes.sizeof(structure) == layout[name]["size"], name


def test_library_reports_the_mirrored_sizes(native):
    library = native.load_library()
    for name, (structure, which) in native.STRUCTS.items():
        assert library.animrad_struct_size(which) == ctypes.sizeof(structure), name
    limits = native.limits()
    assert limits["max_samples"] == 1024 and limits["max_patch_faces"] == 256 and limits["max_threads"] == 1024


def test_library_of_another_version_is_refused(native, monkeypatch):
    monkeypatch.setattr(native, "EXPECTED_VERSION", (0, 1))
    with pytest.raises(native.RadiosityError) as refused:
        native.load_library()
    message = str(refused.value)
    assert str(blender_run.build_folder() / "libanimrad.so") in message
    assert "version 0.5.0" in message and "needs 0.1.x" in message


def test_library_of_another_layout_is_refused(native, monkeypatch):
    class Shorter(ctypes.Structure):
        _fields_ = native._Stats._fields_[:-1]
    monkeypatch.setitem(native.STRUCTS, "animrad_stats", (Shorter, 5))
    with pytest.raises(native.RadiosityError) as refused:
        native.load_library()
    message = str(refused.value)
    assert "animrad_stats" in message and str(ctypes.sizeof(native._Stats)) in message
    assert str(ctypes.sizeof(Shorter)) in message and str(blender_run.build_folder() / "libanimrad.so") in message
