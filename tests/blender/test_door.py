"""The paper's scene, first six frames, stopped after a few hundred shots (every emitter has shot,
which is all these checks need; full convergence of 20,000 faces takes far longer than CI allows):
classification, every frame written, the TV's color per frame in the living room."""

import pytest

import blender_run

FRAMES = range(1, 7)
# Without the ambient term: after 400 shots much of the office's light is unshot, and the ambient
# term spreads it evenly over both rooms (one part, joined by the door's gap), hiding the TV's color.
OPTIONS = ("--frames", "1:6", "--max-shots", "400", "--samples", "8", "--no-ambient")
STATIC = ("Office", "LivingRoom", "OfficeLight1", "OfficeLight2", "OfficeLight3", "Desk", "Cabinet",
          "Sofa", "CoffeeTable", "TV_Body", "TV_Screen")


@pytest.fixture(scope="module")
def door(baked):
    return baked("door", *OPTIONS)


@pytest.fixture(scope="module")
def summary(door, summary_of):
    return summary_of(door.output)


def test_static_objects_are_static_and_the_door_is_dynamic(door):
    """bake.py's stats list each object as the exporter classified it and as the library stored it."""
    classification = door.stats["objects"]
    for name in STATIC:
        assert classification[name]["dynamic"] is False, (name, classification[name])
        assert classification[name]["static_in_library"] is True, (name, classification[name])
    assert classification["Door"]["dynamic"] is True, classification["Door"]
    assert classification["Door"]["static_in_library"] is False, classification["Door"]


@pytest.mark.parametrize("name", STATIC + ("Door",))
def test_every_frame_is_written_with_finite_values(summary, name):
    mesh = summary["objects"][name]
    assert sorted(mesh["radiosity"]) == [f"radiosity_{f:04d}" for f in FRAMES]
    for values in mesh["radiosity"].values():
        assert values["finite"] and values["count"] == mesh["corners"]


def test_stats_count_the_baked_frames(door):
    assert door.stats["frames"] == len(FRAMES)


def test_living_room_takes_the_tv_color_of_each_frame(door, summary):
    """With the door (nearly) shut the living room's only light is the TV, and its walls and
    furniture are gray: the walls' R/G is the screen's R/G in each frame."""
    tv = blender_run.run_script("emission_colors", "TV_Screen", *FRAMES, blend=blender_run.FIXTURES / "door.blend")
    living = summary["objects"]["LivingRoom"]["radiosity"]
    for frame in (1, 2):
        tv_red, tv_green, _ = tv[str(frame)]
        wall_red, wall_green, _ = living[f"radiosity_{frame:04d}"]["mean"]
        assert wall_red / wall_green == pytest.approx(tv_red / tv_green, rel=0.05), frame
    assert (tv["1"][0] / tv["1"][1] > 1.0) != (tv["2"][0] / tv["2"][1] > 1.0), "fixture: frames 1, 2 must differ"


def test_the_office_is_lit_by_its_panels(summary):
    for frame in FRAMES:
        red, green, blue = summary["objects"]["Office"]["radiosity"][f"radiosity_{frame:04d}"]["mean"]
        assert red > blue > 0.0  # warm white panels
