"""Hostile scenes (blend_fixtures/make_hostile.py, written at test time) never crash a bake: each gets
a bake with a warning naming the object, or exactly one `error:` line naming it. Either way the
input .blend stays byte-for-byte the same, and a refused bake leaves no output and no temporary
file next to it."""

import os
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import blender_run
from test_modifiers import stored

GENERATOR = blender_run.FIXTURES / "make_hostile.py"
# Peak memory of a bake refused for its size: Blender itself takes about 300 MB, the refused export
# would have taken tens of GB.
REFUSED_BAKE_MAX_RSS_BYTES = 1 << 30
# The budget of the oversized bake is pinned by an address-space limit, so the case is refused on
# machines of any size (the bake needs hundreds of GB).
OVERSIZED_ADDRESS_SPACE = 16 << 30


@pytest.fixture(scope="module")
def hostile_scenes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    blender_run.check(blender_run.blender("-P", GENERATOR, "--", folder))
    return folder


def bake_copy(hostile_scenes, tmp_path, kind, *options, limits=None):
    """Bakes a copy of the scene to out.blend next to it; returns (process, source, digest before)."""
    source = Path(tmp_path / f"{kind}.blend")
    source.write_bytes((hostile_scenes / f"{kind}.blend").read_bytes())
    digest = blender_run.file_digest(source)
    process = blender_run.bake(source, "--output", tmp_path / "out.blend", "--tolerance", "0.05", "--samples", "8",
                               *options) if limits is None else limits(source)
    return process, source, digest


def assert_refused(process, source, digest, *names):
    blender_run.check_refused(process, *names)
    blender_run.check_untouched(source, digest)


def assert_baked_with_warning(process, source, digest, *names):
    blender_run.check(process)
    warnings = [line for line in process.stderr.splitlines() if line.startswith("warning:")]
    assert any(all(name in line for name in names) for line in warnings), blender_run.describe(process)
    assert blender_run.file_digest(source) == digest
    output = source.parent / "out.blend"
    assert sorted(os.listdir(source.parent)) == sorted([source.name, output.name])
    summary = blender_run.run_script("radiosity_summary", blend=output)
    for obj in summary["objects"].values():
        assert all(frame["finite"] for frame in obj["radiosity"].values())
    return summary


@pytest.mark.parametrize("kind, names", [
    ("nan_vertex", ["NanVertex", "non-finite"]),
    ("inf_vertex", ["InfVertex", "vertex 2"]),
    ("empty_scene", ["nothing to bake"]),
    ("scale_flip", ["'Flipping'", "scale changes sign"]),
    ("topology_build", ["'Growing'", "topology changes"]),
    ("topology_array", ["'Arrayed'", "topology changes"]),
    ("no_emitters", ["nothing emits light in frames 1..2", "'Floor'", "'Crate'", "add a light"]),
    ("powerless_light", ["nothing emits light in frames 1..2", "'Floor'", "add a light"]),
])
def test_refused_naming_the_object(hostile_scenes, tmp_path, kind, names):
    process, source, digest = bake_copy(hostile_scenes, tmp_path, kind)
    assert_refused(process, source, digest, *names)
    assert process.returncode == 1, blender_run.describe(process)


def test_every_problem_is_reported_at_once(hostile_scenes, tmp_path):
    process, source, digest = bake_copy(hostile_scenes, tmp_path, "several_problems")
    assert_refused(process, source, digest, "3 problems stop the bake")
    lines = process.stdout.splitlines() + process.stderr.splitlines()
    problems = lines[lines.index(blender_run.error_lines(process)[0]) + 1:][:4]
    assert sorted(problem.split(":")[0] for problem in problems[:3]) == [
        "  - object 'Arrayed'", "  - object 'Flipping'", "  - object 'Growing'"], problems
    assert "its scale changes sign" in next(p for p in problems if "'Flipping'" in p), problems
    assert problems[3:] == [] or not problems[3].startswith("  "), problems
    assert process.returncode == 1, blender_run.describe(process)


def test_a_light_dark_in_the_baked_frames_is_refused(hostile_scenes, tmp_path):
    """"Rising" has power only from frame 2: frame 1 alone has nothing to light it."""
    assert_refused(*bake_copy(hostile_scenes, tmp_path, "light_from_zero", "--frames", "1:1"),
                   "nothing emits light in frames 1..1", "'Floor'")


@pytest.mark.parametrize("kind, lit_frames", [("sun_only", [True, True]), ("light_from_zero", [False, True])])
def test_a_scene_lit_in_some_frame_is_baked(hostile_scenes, tmp_path, kind, lit_frames):
    process, source, digest = bake_copy(hostile_scenes, tmp_path, kind)
    blender_run.check(process)
    summary = blender_run.run_script("radiosity_summary", blend=tmp_path / "out.blend")
    floor = summary["objects"]["Floor"]["radiosity"]
    assert [floor[name]["max"][0] > 0 for name in sorted(floor)] == lit_frames, floor


@pytest.mark.parametrize("kind, names", [
    ("degenerate", ["'Degenerate'", "3 degenerate triangles"]),
    ("edges_only", ["'Wire'", "no faces"]),
    ("bright_base_color", ["'Bright'", "clamped"]),
    ("no_material", ["'Bare'", "no material"]),
    ("transparent", ["'SeeThrough'", "Alpha", "opaque"]),
    ("diffuse_invisible", ["'Ghost'", "diffuse rays"]),
])
def test_baked_with_a_warning_naming_the_object(hostile_scenes, tmp_path, kind, names):
    summary = assert_baked_with_warning(*bake_copy(hostile_scenes, tmp_path, kind), *names)
    floor = summary["objects"]["Floor"]["radiosity"]
    lit = [frame["max"][0] > 0 for frame in floor.values()]
    assert lit and all(lit), floor


@pytest.mark.parametrize("frames, names", [
    ("5:2", ["5..2", "empty"]),
    ("9990:10010", ["0..9999"]),
    ("-3:2", ["0..9999"]),
    ("1:x", ["--frames", "1:x"]),
])
def test_bad_frame_ranges_are_refused(hostile_scenes, tmp_path, frames, names):
    assert_refused(*bake_copy(hostile_scenes, tmp_path, "no_material", f"--frames={frames}"), *names)


def floor_means(hostile_scenes, tmp_path, kind):
    folder = tmp_path / kind
    folder.mkdir()
    process, source, digest = bake_copy(hostile_scenes, folder, kind, "--tolerance", "1e-4")
    blender_run.check(process)
    summary = blender_run.run_script("radiosity_summary", blend=folder / "out.blend")
    return [frame["mean"] for frame in summary["objects"]["Floor"]["radiosity"].values()]


def test_concave_ngon_lights_like_its_convex_pieces(hostile_scenes, tmp_path):
    """A fan from the L's first corner would cover the missing quarter: a third more light."""
    concave = floor_means(hostile_scenes, tmp_path, "concave")
    pieces = floor_means(hostile_scenes, tmp_path, "concave_reference")
    assert len(concave) == len(pieces) == 2
    for concave_mean, pieces_mean in zip(concave, pieces):
        for a, b in zip(concave_mean, pieces_mean):
            assert b > 0 and abs(a - b) <= 0.01 * b, (concave, pieces)


def run_measured(command, address_space, log_folder):
    """Runs command under an address-space limit; returns (CompletedProcess, its resource usage).
    The output goes through files: waiting with os.wait4 is what gives the child's own peak memory."""
    def limit():
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
    log_folder.mkdir()
    with open(log_folder / "stdout", "w+") as stdout, open(log_folder / "stderr", "w+") as stderr:
        popen = subprocess.Popen(command, stdout=stdout, stderr=stderr, text=True, preexec_fn=limit)
        timer = threading.Timer(blender_run.TIMEOUT_SECONDS, popen.kill)
        timer.start()
        try:
            _, status, usage = os.wait4(popen.pid, 0)
        finally:
            timer.cancel()
        popen.returncode = os.waitstatus_to_exitcode(status)
        stdout.seek(0)
        stderr.seek(0)
        return subprocess.CompletedProcess(command, popen.returncode, stdout.read(), stderr.read()), usage


def test_too_many_frames_for_memory_refused_before_the_export(hostile_scenes, tmp_path):
    """9999 frames of a moving 90000-face grid: refused with the estimate before a frame is read."""
    usage = {}

    def bake_limited(source):
        command = [blender_run.BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", str(source),
                   "-P", str(blender_run.BAKE_SCRIPT), "--", "--output", str(source.parent / "out.blend"),
                   "--frames", "1:9999"]
        process, usage["rusage"] = run_measured(command, OVERSIZED_ADDRESS_SPACE, tmp_path / "logs")
        return process

    scene_folder = tmp_path / "scene"
    scene_folder.mkdir()
    process, source, digest = bake_copy(hostile_scenes, scene_folder, "huge_frames", limits=bake_limited)
    assert_refused(process, source, digest, "'Huge'", "9999 frames", "GB of memory (estimate:")
    estimate = int(blender_run.error_lines(process)[0].split("(estimate: ")[1].split(" ")[0])
    assert estimate > 9999 * 90000 * 24  # unshot radiance alone
    assert usage["rusage"].ru_maxrss * 1024 < REFUSED_BAKE_MAX_RSS_BYTES


def test_linked_duplicates_bake_each_its_own_light(hostile_scenes, tmp_path):
    """"Left" and "Right" share their mesh (Alt+D): each keeps its own light, beside the mesh (a
    carrier each), exactly what they get as single-user copies; removing one's bake keeps the other's."""
    process, source, digest = bake_copy(hostile_scenes, tmp_path, "shared_mesh")
    blender_run.check(process)
    assert blender_run.file_digest(source) == digest
    single, single_baked = tmp_path / "single.blend", tmp_path / "single_baked.blend"
    assert blender_run.run_script("single_user_meshes", single, blend=source)["copied"] == ["Left"]  # Right keeps it
    blender_run.check(blender_run.bake(single, "--output", single_baked, "--tolerance", "0.05", "--samples", "8"))
    report, values = stored(tmp_path / "out.blend", tmp_path)
    single_report, single_values = stored(single_baked, tmp_path)
    for name in ("Left", "Right"):
        assert report["objects"][name]["carrier"] == name + " Radiosity", report["objects"][name]
        assert single_report["objects"][name]["carrier"] is None
        assert np.array_equal(values[name + "/radiosity_0001"], single_values[name + "/radiosity_0001"]), name
        assert all(frame["viewport"]["exact"] for frame in report["objects"][name]["frames"]), report["objects"][name]
    left, right = values["Left/radiosity_0001"].mean(), values["Right/radiosity_0001"].mean()
    assert right > 1.1 * left > 0, (left, right)  # Right is nearer the lamp: one light for both would fail

    removed = blender_run.run_script("remove_one_bake", "Right", tmp_path / "removed.blend", blend=tmp_path / "out.blend")
    assert removed["removed"] == 1
    assert removed["objects"]["Left"] == {"baked": True, "display_modifier": True}, removed
    assert removed["objects"]["Right"] == {"baked": False, "display_modifier": False}, removed
    kept, kept_values = stored(tmp_path / "removed.blend", tmp_path)
    assert np.array_equal(kept_values["Left/radiosity_0001"], values["Left/radiosity_0001"])
    assert all(frame["viewport"]["exact"] for frame in kept["objects"]["Left"]["frames"])
