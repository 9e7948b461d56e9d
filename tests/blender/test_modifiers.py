"""Objects whose modifiers give them other corners than their meshes (blend_fixtures/modifiers.blend:
Subdivision Surface, Mirror, Array, Bevel, Solidify; an open mirrored plane, two-sided) bake as they
render, with the modifiers kept: exactly as the same scene with those modifiers applied, and shown by the display modifier exactly
wherever the object evaluates to the baked corners."""

import numpy as np
import pytest

import blender_run

CARRIED = ["Awning", "Mirrored", "Rounded", "Row", "Slab", "Smooth"]


@pytest.fixture(scope="module")
def applied(tmp_path_factory):
    """modifiers.blend with every modifier applied at render levels, baked like the fixture."""
    folder = tmp_path_factory.mktemp("applied")
    source = blender_run.copy_fixture("modifiers", folder)
    flattened = folder / "applied.blend"
    result = blender_run.run_script("apply_modifiers", flattened, blend=source)
    assert result["applied"] == CARRIED
    output = folder / "applied_baked.blend"
    blender_run.check(blender_run.bake(flattened, "--output", output, *blender_run.DRAFT))
    return output


def stored(blend, folder):
    """scripts/stored_bake.py's report of a baked file, and the values it stores {OBJECT/ATTRIBUTE: (C, 3)}."""
    values = folder / f"{blend.stem}.npz"
    report = blender_run.run_script("stored_bake", values, blend=blend)
    with np.load(values) as arrays:
        return report, {name: arrays[name] for name in arrays.files}


def test_modifiers_bake_as_if_applied(baked, applied, tmp_path):
    report, values = stored(baked("modifiers", *blender_run.DRAFT).output, tmp_path)
    applied_report, applied_values = stored(applied, tmp_path)

    assert sorted(name for name, o in report["objects"].items() if o["carrier"]) == CARRIED
    assert not any(o["carrier"] for o in applied_report["objects"].values())
    # 8 objects and the backs of the open Room, Light and Awning, 2 frames each
    assert sorted(values) == sorted(applied_values) and len(values) == 2 * 11, sorted(values)
    assert "Awning/radiosity_back_0002" in values
    for name in values:  # the same surfaces in the same corner order: the same solve
        assert np.array_equal(values[name], applied_values[name]), name


def test_the_display_shows_the_stored_bake(baked, tmp_path):
    report, _values = stored(baked("modifiers", *blender_run.DRAFT).output, tmp_path)
    # Shown in viewports with fewer corners than they render with: the nearest surface point.
    previewed = {"Smooth", "Rounded"}
    for name, obj in report["objects"].items():
        assert not obj["carrier_in_scene"], name
        for frame in obj["frames"]:
            assert frame["as_rendered"]["exact"], name
            if name in previewed:
                assert not frame["viewport"]["exact"], name
                assert frame["viewport"]["mean"] == pytest.approx(frame["stored_mean"], rel=0.1), name
            else:
                assert frame["viewport"]["exact"], name
    assert report["carriers"] == sorted(name + " Radiosity" for name in CARRIED)
    # The bake evaluated them as they render and left them as they were.
    assert report["objects"]["Smooth"]["modifiers"]["Subdivision"] == {"show_viewport": True, "levels": 1}
    assert report["objects"]["Rounded"]["modifiers"]["Bevel"]["show_viewport"] is False


@pytest.mark.parametrize("engine", ["CYCLES", pytest.param("EEVEE", marks=pytest.mark.skipif(
    blender_run.XVFB_RUN is None, reason="xvfb-run is not installed (Debian package xvfb): Eevee needs a display"))])
def test_renders_show_the_bake_as_of_the_applied_scene(baked, applied, tmp_path, engine):
    """Renders evaluate the modifiers at render levels: the carrier's values by corner index."""
    means = [blender_run.run_script("render_mean", engine, 48, "on", tmp_path / f"{index}.exr", blend=blend,
                                    gl=engine != "CYCLES")
             for index, blend in enumerate((baked("modifiers", *blender_run.DRAFT).output, applied))]
    assert means[0]["mean"] == pytest.approx(means[1]["mean"], rel=1e-3)
    assert min(means[0]["mean"]) > 0.01


def test_a_new_bake_replaces_the_carriers_and_remove_bake_takes_them(baked, tmp_path):
    bake = baked("modifiers", *blender_run.DRAFT)
    result = blender_run.run_script("rebake_and_remove", blend=bake.output)
    assert result["rebake"] == ["FINISHED"] and result["remove"] == ["FINISHED"]
    names = sorted(name + " Radiosity" for name in CARRIED)
    assert result["after_rebake"] == {"carriers": names, "meshes": names}
    assert result["after_remove"] == {"carriers": [], "meshes": []}
    assert result["modifiers"]["Smooth"] == ["Subdivision", "Triangulate"]
    # A modifier added after the display one: the new bake puts the display last again.
    assert result["smooth_modifiers"] == ["Subdivision", "Triangulate", "Radiosity Display"]
    assert result["carrier_corners"] == result["smooth_corners"]
