"""bake.py refuses broken input with a non-zero exit and one `error:` line, never touching the input."""

import pytest

import blender_run


@pytest.fixture(scope="module")
def broken_scenes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("broken")
    scenes = {}
    for kind in ("nan", "no_meshes"):
        scenes[kind] = folder / f"{kind}.blend"
        blender_run.run_script("make_broken_scene", kind, scenes[kind])
    return scenes


@pytest.mark.parametrize("with_output", [True, False], ids=["with-output", "in-place"])
@pytest.mark.parametrize("kind, names", [("nan", ["BrokenMesh"]), ("no_meshes", [])])
def test_broken_scene_is_refused_and_left_unchanged(broken_scenes, tmp_path, kind, names, with_output):
    source = broken_scenes[kind]
    digest = blender_run.file_digest(source)
    output = tmp_path / "out.blend"
    process = blender_run.bake(source, *(["--output", output] if with_output else []))
    blender_run.check_refused(process, *names)
    assert blender_run.file_digest(source) == digest
    assert not output.exists()
    assert not source.with_suffix(".blend1").exists()


def test_inverted_frame_range_is_refused(tmp_path):
    source = blender_run.copy_fixture("moving_emitter", tmp_path)
    digest = blender_run.file_digest(source)
    process = blender_run.bake(source, "--frames", "5:2", "--output", tmp_path / "out.blend")
    blender_run.check_refused(process, "5", "2")
    assert blender_run.file_digest(source) == digest
    assert not (tmp_path / "out.blend").exists()


def test_help_exits_zero_and_lists_the_options():
    process = blender_run.bake(None, "--help")
    assert process.returncode == 0, blender_run.describe(process)
    for option in ("--output", "--frames", "--tolerance", "--max-shots", "--samples", "--mode", "--threads",
                   "--stats", "--export-scene"):
        assert option in process.stdout, option
