"""The headless entry (addon/headless.py, run by bake.py): options refused before any work with exit
status 2, Ctrl-C stopping the solve and saving what it has (3) or aborting (130), the file it wrote
named. Installed from the zip, it bakes with the installed add-on (test_install.py)."""

import json
import os
import signal
import subprocess

import pytest

import blender_run

MAX_THREADS = MAX_SAMPLES = 1024  # animrad.h ANIMRAD_MAX_THREADS, ANIMRAD_MAX_SAMPLES
EXIT_USAGE, EXIT_STOPPED, EXIT_ABORTED = 2, 3, 130
# Far more work than a Ctrl-C test waits for: it must be stopped to end soon, yet ends on its own.
LONG_SOLVE = ("--tolerance", "0", "--max-shots", "20000", "--samples", "64")


def assert_usage_refused(process, source, digest, *needles):
    """Exit 2, one `error:` line with the needles, and no work done: no solve, nothing written."""
    blender_run.check_refused(process, *needles)
    assert process.returncode == EXIT_USAGE, blender_run.describe(process)
    assert "bake:" not in process.stdout, blender_run.describe(process)
    blender_run.check_untouched(source, digest)


@pytest.mark.parametrize("options, needles", [
    (["--threads", "-1"], ["--threads", "at least 0", "-1"]),
    (["--threads", str(MAX_THREADS + 1)], ["--threads", f"at most {MAX_THREADS}"]),
    (["--threads", "two"], ["--threads", "two"]),
    (["--samples", "0"], ["--samples", "at least 1"]),
    (["--samples", str(MAX_SAMPLES + 1)], ["--samples", f"at most {MAX_SAMPLES}"]),
    (["--max-shots", "-5"], ["--max-shots", "at least 0", "-5"]),
    (["--tolerance", "1"], ["--tolerance", "[0, 1)"]),
    (["--tolerance", "-0.01"], ["--tolerance", "[0, 1)"]),
    (["--tolerance", "nan"], ["--tolerance", "nan"]),
    (["--tolerance", "low"], ["--tolerance", "low"]),
    (["--frames", "5:2"], ["--frames", "5..2", "empty"]),
    (["--frames", "1:2:3"], ["--frames", "A:B"]),
    (["--frames", "1:10000"], ["--frames", "0..9999"]),
    (["--mode", "fast"], ["--mode", "fast"]),
    (["--export-only"], ["--export-only needs --export-scene"]),
    (["--export-scene", "{tmp}/scene.animrad", "--export-only"], ["--output", "--export-only"]),
    (["--unknown-option"], ["--unknown-option"]),
], ids=lambda value: " ".join(value) if isinstance(value, list) and value[0].startswith("--") else None)
def test_bad_option_is_refused_before_any_work(tmp_path, options, needles):
    source = blender_run.copy_fixture("cornell", tmp_path / "in")
    digest = blender_run.file_digest(source)
    options = [option.format(tmp=tmp_path) for option in options]
    process = blender_run.bake(source, "--output", tmp_path / "out.blend", *options)
    assert_usage_refused(process, source, digest, *needles)
    assert os.listdir(tmp_path) == ["in"]


def test_bake_without_a_saved_file_is_refused():
    process = blender_run.bake(None, "--max-shots", "1")
    blender_run.check_refused(process, "open a saved .blend file")
    assert process.returncode == EXIT_USAGE, blender_run.describe(process)


@pytest.mark.parametrize("option", ["--output", "--stats", "--export-scene"])
@pytest.mark.parametrize("problem", ["folder", "missing folder"])
def test_unwritable_destination_is_refused_before_the_bake(tmp_path, option, problem):
    source = blender_run.copy_fixture("cornell", tmp_path / "in")
    digest = blender_run.file_digest(source)
    target = tmp_path / "a_folder" if problem == "folder" else tmp_path / "missing" / "file"
    if problem == "folder":
        target.mkdir()
    others = [] if option == "--output" else ["--output", tmp_path / "out.blend"]
    process = blender_run.bake(source, option, target, *others)
    assert_usage_refused(process, source, digest, option, str(target))
    assert sorted(os.listdir(tmp_path)) == sorted(["in"] + (["a_folder"] if problem == "folder" else []))
    if problem == "folder":
        assert os.listdir(target) == []


def test_output_is_named_and_never_the_temporary_file(baked):
    result = baked("cornell", *blender_run.DRAFT)
    assert f"wrote {result.output}" in result.process.stdout.splitlines()
    assert ".tmp.blend" not in result.process.stdout + result.process.stderr
    assert result.stats["stopped"] is False


def run_until_progress_then_interrupt(command):
    """Runs command, sends SIGINT once the first `bake:` progress line is out, returns the process
    with all its output (stderr merged into stdout)."""
    command = [str(part) for part in command]
    popen = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in popen.stdout:
            lines.append(line)
            if line.startswith("bake:"):
                popen.send_signal(signal.SIGINT)
                break
        lines.extend(popen.stdout)
        popen.wait(timeout=blender_run.TIMEOUT_SECONDS)
    finally:
        if popen.poll() is None:
            popen.kill()
    return subprocess.CompletedProcess(command, popen.returncode, "".join(lines), "")


def test_ctrl_c_stops_the_solve_and_saves_the_results_so_far(tmp_path, summary_of):
    source = blender_run.copy_fixture("cornell", tmp_path / "in")
    digest = blender_run.file_digest(source)
    output, stats = tmp_path / "stopped.blend", tmp_path / "stats.json"
    command = [blender_run.BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", source,
               "-P", blender_run.BAKE_SCRIPT, "--", "--output", output, "--stats", stats, *LONG_SOLVE,
               *blender_run.PER_FRAME]
    process = run_until_progress_then_interrupt(command)

    assert process.returncode == EXIT_STOPPED, blender_run.describe(process)
    lines = process.stdout.splitlines()
    assert any(line.startswith("bake: Ctrl-C: stopped after") for line in lines), blender_run.describe(process)
    assert f"wrote {output}" in lines, blender_run.describe(process)
    assert any(line.startswith("stopped by Ctrl-C") and str(output) in line for line in lines)
    report = json.loads(stats.read_text())
    assert report["stopped"] is True
    assert 1 <= report["shots"] < 20000
    summary = summary_of(output)
    for name, mesh in summary["objects"].items():
        values = mesh["radiosity"]["radiosity_0001"]
        assert values["count"] == mesh["corners"] and values["finite"], name
    assert max(summary["objects"]["Light"]["radiosity"]["radiosity_0001"]["max"]) > 0
    blender_run.check_untouched(source, digest)
    assert sorted(os.listdir(tmp_path)) == sorted(["in", output.name, stats.name])


@pytest.mark.parametrize("in_place", [False, True], ids=["to-output", "in-place"])
def test_second_ctrl_c_aborts_without_saving(tmp_path, in_place):
    source = blender_run.copy_fixture("cornell", tmp_path / "in")
    digest = blender_run.file_digest(source)
    output = tmp_path / "out.blend"
    process = blender_run.blender("-P", blender_run.SCRIPTS / "interrupted_bake.py", "--", "2",
                                  *([] if in_place else ["--output", output]), *LONG_SOLVE, blend=source)
    blender_run.check_refused(process, "aborted by Ctrl-C", "nothing was saved")
    assert process.returncode == EXIT_ABORTED, blender_run.describe(process)
    blender_run.check_untouched(source, digest)
    assert not output.exists()
