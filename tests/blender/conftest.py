"""Shared, session-wide bakes of the committed fixtures (each fixture/option set is baked once).

Bakes always run on a copy of the fixture in a temporary folder, so a misbehaving bake.py can never
touch the committed files."""

import json
from dataclasses import dataclass
from pathlib import Path

import pytest

import blender_run


@dataclass
class Bake:
    source: Path   # the copy of the fixture that was baked (with --output it must stay unchanged)
    output: Path
    stats: dict
    process: object
    source_digest_before: str


@pytest.fixture(scope="session")
def baked(tmp_path_factory):
    """baked(fixture_name, *options) -> Bake; bakes with --output and --stats, asserts success."""
    cache = {}

    def bake(name, *options):
        key = (name, options)
        if key not in cache:
            folder = tmp_path_factory.mktemp(f"bake_{name}")
            source = blender_run.copy_fixture(name, folder)
            digest = blender_run.file_digest(source)
            output, stats_path = folder / f"{name}_baked.blend", folder / "stats.json"
            process = blender_run.check(blender_run.bake(
                source, "--output", output, "--stats", stats_path, *options))
            cache[key] = Bake(source, output, json.loads(stats_path.read_text()), process, digest)
        return cache[key]

    return bake


@pytest.fixture(scope="session")
def summary_of():
    """summary_of(blend) -> the radiosity_summary inspection of that file (cached)."""
    cache = {}

    def summarise(blend):
        if blend not in cache:
            cache[blend] = blender_run.run_script("radiosity_summary", blend=blend)
        return cache[blend]

    return summarise


@dataclass
class SharedMaterialScene:
    before: Path   # unbaked
    after: Path    # baked through the add-on's write-back
    result: dict   # the radiance written per object, the Glow color, the write-back's warnings


@pytest.fixture(scope="session")
def shared_material_scene(tmp_path_factory):
    """scripts/shared_material_scene.py's scene: baked and unbaked objects sharing materials."""
    folder = tmp_path_factory.mktemp("shared_material")
    before, after = folder / "before.blend", folder / "after.blend"
    result = blender_run.run_script("shared_material_scene", before, after)
    return SharedMaterialScene(before, after, result)
