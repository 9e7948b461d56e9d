"""Accuracy case 11 (docs/ACCURACY.md), equivalence on the door fixture: bake.py exports
blend_fixtures/door.blend (all 40 frames) to a scene file, and the C program test_accuracy_door
(tests/c/test_accuracy_door.c, built next to the library under test) checks on it that each frame
of a simultaneous solve equals its one-frame replay, and that simultaneous and per-frame solves run
to convergence agree."""

import subprocess
from pathlib import Path

import blender_run

TIMEOUT_SECONDS = 1800  # a hang guard: the program takes about 7 min on a busy 2-core machine


def test_door_frames_equal_one_frame_replays_and_both_modes_converge_together(tmp_path):
    program = blender_run.build_folder() / "test_accuracy_door"
    assert program.exists(), f"{program} is missing: build the C tests (cmake --build)"
    source = blender_run.copy_fixture("door", tmp_path)
    scene = tmp_path / "door.animrad"
    blender_run.check(blender_run.bake(source, "--export-scene", scene, "--export-only"))
    process = subprocess.run([str(program), str(scene)], capture_output=True, text=True, timeout=TIMEOUT_SECONDS)
    print(process.stdout)
    assert process.returncode == 0, f"{program} {scene}\n{process.stdout}\n{process.stderr[-6000:]}"
