"""The baked file shows each frame's own radiosity without the add-on: the display modifier's
attribute equals radiosity_NNNN of the current frame, and a command-line render shows it."""

import pytest

import blender_run

DISPLAY_ATTRIBUTE = "radiosity"  # the attribute the bake's display modifier stores


def test_display_attribute_follows_the_frame_without_the_addon(baked):
    frames = (1, 5, 10)
    shown = blender_run.run_script("display_attribute", DISPLAY_ATTRIBUTE, *frames,
                                   blend=baked("moving_emitter", *blender_run.MOVING_EMITTER).output)
    assert shown["addon_loaded"] is False
    assert sorted(shown["objects"]) == ["Lamp", "Room", "Table"]
    for name, per_frame in shown["objects"].items():
        for frame in frames:
            entry = per_frame[str(frame)]
            assert entry["stored"] and entry["found"], (name, frame, entry)
            assert entry["domain"] == "CORNER" and entry["same_count"], (name, frame, entry)
            assert entry["max_abs_diff"] <= 1e-6, (name, frame, entry)


@pytest.mark.parametrize("material", ["own", "as-baked"])
def test_a_render_without_the_addon_shows_each_frames_radiosity(baked, summary_of, tmp_path, material):
    """An orthographic top view of the floor of animated_material (gray turning red), rendered from
    the command line with the floor emitting its display attribute (through our material, or through
    its own material with the bake's light group): the image mean of each frame is the floor's mean
    radiosity of that frame."""
    bake = baked("animated_material", *blender_run.DRAFT)
    view = tmp_path / "view.blend"
    setup = blender_run.run_script("attribute_render_setup", material, "Floor", DISPLAY_ATTRIBUTE, "2.0", "4.0",
                                   view, blend=bake.output)
    assert setup["addon_loaded"] is False
    frames = (1, 10)
    blender_run.check(blender_run.blender("-o", tmp_path / "render_####", "-f", ",".join(map(str, frames)),
                                          blend=view))
    images = [tmp_path / f"render_{frame:04d}.exr" for frame in frames]
    means = blender_run.run_script("image_mean", *images)
    floor = summary_of(bake.output)["objects"]["Floor"]["radiosity"]
    for frame, image in zip(frames, images):
        assert means[image.name] == pytest.approx(floor[f"radiosity_{frame:04d}"]["mean"], rel=0.03), frame
    assert means[images[1].name][1] < 0.5 * means[images[0].name][1], "the floor must turn red"
