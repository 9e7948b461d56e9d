"""bake.py on the static Cornell room: attributes, emitter values, stats file, progress lines, input untouched."""

import math
import re

import pytest

import blender_run

MESHES = ("Room", "ShortBox", "TallBox", "Light")
LIGHT_RADIANCE = [12.0 * c for c in (1.0, 0.85, 0.65)]  # make_cornell.py: Emission shader, no reflection
RUNNING_LINE = re.compile(r"bake: \d+ % \([\d,]+ shots?, residual \d\.\de[+-]\d\d\), "
                          r"(about \d+ (s|min) left|about \d+ h \d+ min left|time left \u2014)")
FINAL_LINE = re.compile(r"bake: 100 % \(([\d,]+) shots?, residual \d\.\de[+-]\d\d\)")
STATS_KEYS = ("solve_seconds", "export_seconds", "write_seconds", "shots", "rays", "frames", "history")


@pytest.fixture(scope="module")
def cornell(baked):
    return baked("cornell", *blender_run.DRAFT)


@pytest.fixture(scope="module")
def summary(cornell, summary_of):
    return summary_of(cornell.output)


@pytest.mark.parametrize("name", MESHES)
def test_every_mesh_gets_a_finite_float_color_corner_attribute(summary, name):
    mesh = summary["objects"][name]
    assert mesh["attributes"].get("radiosity_0001") == {"domain": "CORNER", "data_type": "FLOAT_COLOR"}
    values = mesh["radiosity"]["radiosity_0001"]
    assert values["count"] == mesh["corners"]
    assert values["finite"]
    assert min(values["min"]) >= 0.0
    assert max(values["max"]) > 0.0, f"{name} receives no light"


def test_only_the_baked_frame_is_written(summary):
    for name in MESHES:
        assert list(summary["objects"][name]["radiosity"]) == ["radiosity_0001"]


def test_emitter_reads_its_emission(summary):
    light = summary["objects"]["Light"]["radiosity"]["radiosity_0001"]
    assert light["min"] == pytest.approx(LIGHT_RADIANCE, rel=1e-4)
    assert light["max"] == pytest.approx(LIGHT_RADIANCE, rel=1e-4)


def test_red_and_green_walls_bleed_onto_the_boxes(summary):
    """The room's mean is white light tinted by both colored walls; boxes see them too."""
    for name in ("ShortBox", "TallBox"):
        red, green, blue = summary["objects"][name]["radiosity"]["radiosity_0001"]["mean"]
        assert red > blue and green > blue, name  # warm light, plus red and green bounces


def test_stats_file_has_the_documented_keys(cornell):
    stats = cornell.stats
    for key in STATS_KEYS:
        assert key in stats, f"stats JSON lacks {key!r}: {sorted(stats)}"
    assert stats["frames"] == 1
    assert stats["shots"] > 0 and stats["rays"] > 0
    for key in ("solve_seconds", "export_seconds", "write_seconds"):
        assert math.isfinite(stats[key]) and stats[key] >= 0.0
    history = stats["history"]
    assert len(history) == stats["shots"]
    residuals = [entry[2] for entry in history]
    assert all(math.isfinite(r) for r in residuals)
    assert residuals[-1] < residuals[0]


def test_progress_is_printed_from_the_first_shot_to_the_end(cornell):
    """bake.py prints "bake: ..." at the first shot, then every few seconds, and a last line with the
    final shot count before the summary."""
    lines = cornell.process.stdout.splitlines()
    progress = [i for i, line in enumerate(lines) if line.startswith("bake: ")]
    assert len(progress) >= 2, cornell.process.stdout
    for i in progress[:-1]:
        assert RUNNING_LINE.fullmatch(lines[i]), lines[i]
    final = FINAL_LINE.fullmatch(lines[progress[-1]])
    assert final and int(final.group(1).replace(",", "")) == cornell.stats["shots"], lines[progress[-1]]
    assert [line for line in lines[progress[-1] + 1:] if line.startswith("baked ")], cornell.process.stdout


def test_with_output_the_input_file_is_not_written(cornell):
    assert blender_run.file_digest(cornell.source) == cornell.source_digest_before
    assert not cornell.source.with_suffix(".blend1").exists()


def test_rebaking_replaces_the_attributes(cornell, summary, summary_of, tmp_path):
    output = tmp_path / "rebaked.blend"
    blender_run.check(blender_run.bake(cornell.output, "--output", output, *blender_run.DRAFT))
    again = summary_of(output)
    for name in MESHES:
        assert again["objects"][name]["attributes"] == summary["objects"][name]["attributes"]
        assert again["objects"][name]["modifiers"] == summary["objects"][name]["modifiers"]
        assert again["objects"][name]["radiosity"] == summary["objects"][name]["radiosity"]  # deterministic


def test_without_output_the_input_is_baked_in_place_with_a_backup(tmp_path, summary):
    source = blender_run.copy_fixture("cornell", tmp_path)
    digest = blender_run.file_digest(source)
    blender_run.check(blender_run.bake(source, *blender_run.DRAFT))
    assert source.with_suffix(".blend1").exists()
    assert blender_run.file_digest(source.with_suffix(".blend1")) == digest
    in_place = blender_run.run_script("radiosity_summary", blend=source)
    assert in_place["objects"]["Light"]["radiosity"] == summary["objects"]["Light"]["radiosity"]
