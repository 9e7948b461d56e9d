"""Blender's lights never block light, nor do objects whose shadow ray visibility is off: an area
light under a ceiling used to cast a black square onto it (the floor's light could not reach the
ceiling through the light's quad)."""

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
