"""The operator's interactive path (invoke -> frames read from a modal timer -> solve on a worker
thread while events pass through; Stop keeps, Esc cancels; undo) in a Blender with a real window
under Xvfb: `blender -b` runs execute() only and fires no timers.

The driving script (scripts/interactive_bake.py) waits on what the bake reports, never on fixed
delays, so a busy machine makes a run slower, not wrong. Each run still has a hard timeout, far
beyond any of these bakes, and is killed with its Xvfb (one process group) when it expires; the
script gives up on its own before that.
"""

import json
import os
import shutil
import signal
import subprocess

import pytest

import blender_run

XVFB_RUN = shutil.which("xvfb-run")
SCRIPT = blender_run.SCRIPTS / "interactive_bake.py"
TIMEOUT_SECONDS = 600
KILL_GRACE_SECONDS = 10
BAKED_MESHES = ("Room", "ShortBox", "TallBox", "Light")

pytestmark = pytest.mark.skipif(
    XVFB_RUN is None, reason="xvfb-run is not installed (Debian package xvfb): the interactive bake needs a window")


def stop_process_group(process):
    """Ends xvfb-run, Xvfb and Blender: SIGTERM first, so Xvfb removes its display lock file."""
    os.killpg(process.pid, signal.SIGTERM)
    try:
        return process.communicate(timeout=KILL_GRACE_SECONDS)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        return process.communicate()


def run_interactive(mode, folder, fixture="cornell"):
    """Runs the script in a windowed Blender on a copy of a fixture; returns its result json."""
    blend = blender_run.copy_fixture(fixture, folder)
    result_path = folder / f"{mode}.json"
    command = [XVFB_RUN, "-a", "-s", "-screen 0 1280x720x24",
               blender_run.BLENDER, "--factory-startup", "--enable-event-simulate", "--python-exit-code", "1",
               str(blend), "--python", str(SCRIPT), "--", mode, str(result_path)]
    # Blender writes quit.blend (and xvfb-run its auth file) into the temporary folder: keep them here.
    environment = dict(os.environ, TMPDIR=str(folder), TEMP=str(folder), **blender_run.returning_user_folders(folder / "user"))
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=environment, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=TIMEOUT_SECONDS)
    except subprocess.TimeoutExpired:
        stdout, stderr = stop_process_group(process)
        pytest.fail(f"no exit after {TIMEOUT_SECONDS} s\n"
                    + blender_run.describe(subprocess.CompletedProcess(command, None, stdout, stderr)))
    finished = subprocess.CompletedProcess(command, process.returncode, stdout, stderr)
    assert process.returncode == 0, blender_run.describe(finished)
    assert result_path.exists(), "no result file\n" + blender_run.describe(finished)
    result = json.loads(result_path.read_text())
    assert "error" not in result, result["error"] + "\n" + blender_run.describe(finished)
    assert result["background"] is False
    assert result["invoke"] == ["RUNNING_MODAL"], "invoke() must start the modal bake, not fall back to execute()"
    return result


def assert_baked(values, frames):
    for name in BAKED_MESHES:
        entry = values[name]
        assert entry["radiosity_attributes"] == ["radiosity_%04d" % f for f in frames], name
        assert entry["display_modifier"], name
        summary = entry["radiosity_0001"]
        assert summary["count"] > 0 and summary["finite"], (name, summary)
        assert min(summary["min"]) >= 0.0 and max(summary["max"]) > 0.0, (name, summary)


def test_interactive_bake_writes_the_results_and_undo_removes_them(tmp_path):
    result = run_interactive("finish", tmp_path)
    assert result["observed"]["outcome"] == ["FINISHED"]
    assert result["observed"]["stopped"] is False
    assert result["observed"]["timer_events"] >= 1, "the modal timer never fired"
    assert "RADIOSITY_OT_bake" in result["registered_operators"]
    assert_baked(result["values"], [1])
    icon, message, _warnings = result["last_outcome"]  # what the panel shows after the bake
    assert icon == "CHECKMARK" and message.startswith("Baked 1 frame in "), message
    assert result["after"]["frame"] == result["before"]["frame"]
    before, after = result["before"], result["after"]
    assert after["view_transform"] == before["view_transform"] and after["material_override"] is None
    screen = before["screen"]
    assert after["viewport_shading"][screen] and all(shading == [kind, 'FLAT', 'VERTEX'] for shading, (kind, _, _)
                                                     in zip(after["viewport_shading"][screen],
                                                            before["viewport_shading"][screen]))
    others = {name: shadings for name, shadings in before["viewport_shading"].items() if name != screen}
    assert {name: after["viewport_shading"][name] for name in others} == others, "other screens must not change"
    assert result["after_undo"] == before, "undo must give back the viewports too"
    assert result["after_redo"]["viewport_shading"] == after["viewport_shading"]
    assert result["after_redo"]["objects"] == after["objects"]
    assert result["after_remove"] == before, "Remove Bake must give back the file and the viewports"
    assert result["after_remove_undo"]["objects"] == after["objects"]
    assert result["after_remove_undo"]["viewport_shading"] == after["viewport_shading"]


def test_interactive_bake_of_modifiers_keeps_them_and_undoes_exactly(tmp_path):
    """blend_fixtures/modifiers.blend: the frames are read with the modifiers set as they render,
    in the modal timer, and set back; the carriers come and go with the bake, its undo, redo, Remove
    Bake and that one's undo."""
    result = run_interactive("finish", tmp_path, fixture="modifiers")
    assert result["observed"]["outcome"] == ["FINISHED"]
    before, after = result["before"], result["after"]
    carriers = sorted(name + " Radiosity" for name in ("Awning", "Mirrored", "Rounded", "Row", "Slab", "Smooth"))
    assert sorted(set(after["data_objects"]) - set(before["data_objects"])) == carriers
    display = ["Radiosity Display", True, None]
    assert before["objects"]["Smooth"]["modifiers"] == [["Subdivision", True, 1]]
    assert before["objects"]["Rounded"]["modifiers"] == [["Bevel", False, None]]
    for name in ("Smooth", "Rounded"):
        assert after["objects"][name]["modifiers"] == before["objects"][name]["modifiers"] + [display], name
    assert result["after_undo"] == before
    assert result["after_redo"]["data_objects"] == after["data_objects"]
    assert result["after_remove"] == before
    assert result["after_remove_undo"]["data_objects"] == after["data_objects"]


def test_stop_keeps_the_result_while_the_user_works_in_the_viewport(tmp_path):
    result = run_interactive("stop", tmp_path)
    during = result["during"]
    assert during["rotated"], "the orbit key did not reach the 3D view during the bake"
    assert during["frame_after"] == during["frame_before"] + 1, "the frame key did not reach the timeline"
    assert during["solve_running"], "the solve had ended before Stop: stopping was not tested"
    assert result["stop"] == ["FINISHED"]
    observed = result["observed"]
    assert observed["outcome"] == ["FINISHED"] and observed["stopped"] is True
    assert observed["shots"] < 20000, "Stop did not end the bake"
    assert_baked(result["values"], [1, 2, 3])
    assert result["last_outcome"][1].startswith("Stopped early, kept 3 frames in "), result["last_outcome"]


def test_escape_cancels_and_leaves_the_scene_as_it_was(tmp_path):
    result = run_interactive("cancel", tmp_path)
    observed = result["observed"]
    assert observed["esc"] is not None, "the simulated Esc never reached the operator"
    assert observed["esc"]["solve_running"], "Esc came after the solve had ended: the cancel was not tested"
    assert observed["outcome"] == ["CANCELLED"]
    assert "RADIOSITY_OT_bake" not in result["registered_operators"]
    for name in BAKED_MESHES:
        values = result["values"][name]
        assert values["radiosity_attributes"] == [], name
        assert not values["display_modifier"], name
    assert result["before"]["frame"] == [2, 0.0]
    assert result["after"] == result["before"]
    assert result["last_outcome"][:2] == ["CANCEL", "Bake cancelled; nothing was changed"]


def test_loading_a_file_during_the_bake_ends_it_cleanly(tmp_path):
    result = run_interactive("reload", tmp_path)
    assert result["reloaded"] == {"running_bake": False, "solve_alive": False, "native_scene_freed": True}


def test_interactive_bake_renders_a_sky_texture_world_from_its_timer(tmp_path):
    """blend_fixtures/sun_room.blend: Cycles renders the world (and its sun disc) in the modal
    timer, in a scene of its own that goes again with everything it made."""
    result = run_interactive("finish", tmp_path, fixture="sun_room")
    assert result["observed"]["outcome"] == ["FINISHED"]
    _icon, message, warnings = result["last_outcome"]
    assert message.startswith("Baked 2 frames in ") and not [w for w in warnings if "world" in w], (message, warnings)
    summary = result["values"]["Room"]["radiosity_0001"]
    assert summary["count"] > 0 and summary["finite"] and max(summary["max"]) > 1.0, summary
    assert result["after"]["data_objects"] == result["before"]["data_objects"]
    assert result["after_remove"] == result["before"], "Remove Bake must give back the file and the viewports"
