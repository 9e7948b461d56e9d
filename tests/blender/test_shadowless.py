"""Blender's lights never block light, nor do objects whose shadow ray visibility is off: an area
light under a ceiling used to cast a black square onto it (the floor's light could not reach the
ceiling through the light's quad)."""

import numpy as np
import pytest

import blender_run


def test_area_lights_and_objects_without_shadow_visibility_cast_no_shadow():
    result = blender_run.run_script("shadowless_objects")
    assert result["outcome"] == ["FINISHED"]
    # Above the light the ceiling sees the brightly lit floor right below: at least as bright as
    # around the light (with the light's quad blocking, about 0).
    assert result["ceiling_above_light"] >= 0.9 * result["ceiling_around_light"] > 0.0, result
    # The floor under the box is lit through it, as brightly as the floor beside it (under the
    # light's centre, a little brighter); blocked, it would be dark.
    assert result["floor_under_box"] >= 0.9 * result["floor_around_box"] > 0.0, result


def floor_values(light_type, mode):
    result = blender_run.run_script("shadowless_light", light_type, mode)
    assert result["outcome"] == ["FINISHED"]
    return np.array(result["values"]).reshape(-1, 3), np.array(result["positions"])


@pytest.mark.parametrize("light_type", ["POINT", "AREA"])
def test_a_light_with_cast_shadow_off_lights_through_everything(light_type):
    """A point or area light with Cast Shadow off lights the floor under a box as if the box were
    not there (as in Cycles): the floor reads what it reads with the box hidden; with Cast Shadow
    on the box's shadow is dark (so the comparison can fail)."""
    through, positions = floor_values(light_type, "off")
    unblocked, _ = floor_values(light_type, "hidden")
    shadowed, _ = floor_values(light_type, "on")
    assert through == pytest.approx(unblocked, rel=1e-5, abs=1e-7)
    lamp = np.array([0.2, 0.1, 2.0])  # shadowless_light.py's; the box spans |x|, |y| < 0.5 at z 0.8 .. 1.2
    crossing = positions + (lamp - positions) * 0.5  # where the way to the lamp passes z = 1
    # Where the way to every point of the lamp (at most 0.15 from its centre) passes the box.
    under_box = (np.abs(crossing[:, 0]) < 0.3) & (np.abs(crossing[:, 1]) < 0.3)
    assert under_box.sum() > 0 and shadowed[under_box].max() < 0.05 * unblocked[under_box].min()
