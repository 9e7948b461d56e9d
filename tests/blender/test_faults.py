"""Faults during a bake never lose work: a write-back that fails midway is rolled back to exactly the
previous state, and a save that fails (read-only folder, full disk) leaves the previous file intact
and no temporary file behind."""

import contextlib
import os
import resource
import shutil
import signal
import subprocess

import pytest

import blender_run

SCRIPT = blender_run.SCRIPTS / "faulty_bake.py"
# Far below the size of the saved scene (about 65 KB, compressed): the save runs out of "disk" midway.
FULL_DISK_FILE_BYTES = 16 * 1024
SCENE = "no_material"  # a small lit floor of blend_fixtures/make_hostile.py: bakes in a second


@pytest.fixture(scope="module")
def small_scene(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fault_scene")
    blender_run.check(blender_run.blender("-P", blender_run.FIXTURES / "make_hostile.py", "--", folder, SCENE))
    return folder / f"{SCENE}.blend"


def copy_scene(small_scene, folder):
    folder.mkdir(parents=True, exist_ok=True)
    source = folder / small_scene.name
    source.write_bytes(small_scene.read_bytes())
    return source


def assert_nothing_written(process, source, digest, *needles):
    blender_run.check_refused(process, *needles)
    blender_run.check_untouched(source, digest)


def test_write_back_failing_midway_rolls_back_exactly(baked):
    """A file holding an earlier bake, so the rollback also restores the attributes set aside."""
    result = blender_run.run_script("faulty_bake", "writeback", blend=baked("cornell", *blender_run.DRAFT).output)
    assert result["raised"], result
    assert result["written"] == result["total"] // 2 > 0
    assert result["before"]["objects"]["Light"]["attributes"].get("radiosity_0001"), "needs an earlier bake"
    assert result["after"] == result["before"]
    assert result["rebaked_frames"] > 0


def test_write_back_failing_midway_keeps_the_earlier_carriers(baked):
    """Objects whose bake is in carriers (blend_fixtures/modifiers.blend): the earlier carriers and
    the modifiers' settings come back as they were, and no new carrier stays."""
    result = blender_run.run_script("faulty_bake", "writeback", blend=baked("modifiers", *blender_run.DRAFT).output)
    assert result["raised"], result
    assert "Smooth Radiosity" in result["before"]["objects"], "needs an earlier bake"
    assert result["after"] == result["before"]


def test_write_back_failing_midway_in_compact_storage_leaves_no_carrier(baked):
    """Compact storage over an earlier bake of every frame: the carriers made before the fault go,
    and the earlier attributes come back."""
    result = blender_run.run_script("faulty_bake", "writeback", "0.002",
                                    blend=baked("cornell", *blender_run.DRAFT).output)
    assert result["raised"], result
    assert result["written"] == result["total"] // 2 > 0
    assert result["before"]["objects"]["Light"]["attributes"].get("radiosity_0001"), "needs an earlier bake"
    assert result["after"] == result["before"]
    assert result["rebaked_frames"] > 0


def test_write_back_failing_midway_restores_the_materials(shared_material_scene):
    """A file never baked, whose materials the bake changes: a shared one, an empty slot, no slot,
    a material without nodes."""
    result = blender_run.run_script("faulty_bake", "writeback", blend=shared_material_scene.before)
    assert result["raised"], result
    assert result["after"] == result["before"]
    assert result["after"]["objects"]["NoMaterial"]["materials"] == []
    assert result["rebaked_frames"] > 0


def test_bake_py_failing_in_write_back_saves_nothing(small_scene, tmp_path):
    source = copy_scene(small_scene, tmp_path)
    digest = blender_run.file_digest(source)
    process = blender_run.blender("-P", SCRIPT, "--", "bake_py", "--output", tmp_path / "out.blend",
                                  *blender_run.DRAFT, blend=source)
    assert_nothing_written(process, source, digest, "injected fault")


@contextlib.contextmanager
def read_only(folder):
    """Makes folder refuse new files, also for root (who ignores permission bits): chattr +i."""
    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        try:
            yield
        finally:
            os.chmod(folder, 0o755)
        return
    if not shutil.which("chattr") or subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode:
        pytest.skip("running as root on a file system without chattr +i: no way to make a folder read-only")
    try:
        yield
    finally:
        subprocess.run(["chattr", "-i", str(folder)], check=True)


@pytest.mark.parametrize("in_place", [False, True], ids=["to-output", "in-place"])
def test_save_into_a_read_only_folder_is_refused_before_baking(small_scene, tmp_path, in_place):
    source_folder, output_folder = tmp_path / "input", tmp_path / "output"
    output_folder.mkdir()
    source = copy_scene(small_scene, source_folder)
    digest = blender_run.file_digest(source)
    with read_only(source_folder if in_place else output_folder):
        process = blender_run.bake(source, *([] if in_place else ["--output", output_folder / "out.blend"]),
                                   *blender_run.DRAFT)
    assert_nothing_written(process, source, digest, "not writable")
    assert os.listdir(output_folder) == []
    assert "baked" not in process.stdout, "refused only after the bake"


def without_disk_space():
    """In the child: files cannot grow past FULL_DISK_FILE_BYTES, and writing past it fails (EFBIG)
    instead of killing the process (SIGXFSZ ignored), as writes to a full disk fail."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (FULL_DISK_FILE_BYTES, FULL_DISK_FILE_BYTES))


@pytest.mark.parametrize("in_place", [False, True], ids=["to-output", "in-place"])
def test_save_on_a_full_disk_keeps_the_previous_file(small_scene, tmp_path, in_place):
    source = copy_scene(small_scene, tmp_path)
    digest = blender_run.file_digest(source)
    command = [blender_run.BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", str(source),
               "-P", str(blender_run.BAKE_SCRIPT), "--", *([] if in_place else ["--output", str(tmp_path / "o.blend")]),
               *blender_run.DRAFT]
    process = subprocess.run(command, capture_output=True, text=True, timeout=blender_run.TIMEOUT_SECONDS,
                             preexec_fn=without_disk_space)
    assert_nothing_written(process, source, digest, "cannot save", "File too large")
