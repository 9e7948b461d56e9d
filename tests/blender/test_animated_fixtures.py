"""Per-frame changes: an object that appears, an emitter that moves, a material that changes."""

import pytest

import blender_run


def frame_name(frame):
    return f"radiosity_{frame:04d}"


def ratio(rgb, a=0, b=1):
    return rgb[a] / rgb[b]


def test_ghost_reads_zero_before_it_appears_and_is_lit_after(baked, summary_of):
    ghost = summary_of(baked("appearing_object", *blender_run.DRAFT).output)["objects"]["Ghost"]["radiosity"]
    for frame in range(1, 6):
        values = ghost.get(frame_name(frame))
        assert values is None or max(values["max"]) == 0.0, (frame, values)
    for frame in range(6, 11):
        values = ghost[frame_name(frame)]
        assert values["finite"] and min(values["mean"]) > 0.0, (frame, values)


def test_the_room_is_baked_in_every_frame_of_the_range(baked, summary_of):
    room = summary_of(baked("appearing_object", *blender_run.DRAFT).output)["objects"]["Room"]["radiosity"]
    assert sorted(room) == [frame_name(f) for f in range(1, 11)]


def test_light_follows_the_moving_lamp(baked):
    """The lamp crosses from x = -1.4 to x = +1.4 in a room symmetric about x = 0: the lit side
    swaps, and frame 10 mirrors frame 1 (within 6 %: the lamp's back, 1 cm under the ceiling, lights
    ceiling faces straddling its outline, which pass on a share of that light that depends on how
    each frame's patches split the ceiling: docs/ALGORITHM.md §2a; measured 4.6 %)."""
    bake = baked("moving_emitter", *blender_run.MOVING_EMITTER)
    sides = blender_run.run_script("corner_side_means", "Room", "x", blend=bake.output)
    first, last = sides[frame_name(1)], sides[frame_name(10)]
    assert first["below"][1] > 1.2 * first["above"][1]
    assert last["above"][1] > 1.2 * last["below"][1]
    assert last["above"] == pytest.approx(first["below"], rel=0.06)
    assert last["below"] == pytest.approx(first["above"], rel=0.06)
    middle = [sides[frame_name(f)]["below"][1] for f in range(1, 11)]
    # Frame by frame within 2 % (measured: +1.5 % from frame 2 to 3, the same cause as above).
    assert all(later <= 1.02 * earlier for earlier, later in zip(middle, middle[1:])), \
        "the side the lamp leaves must darken frame by frame"
    assert middle[-1] < 0.5 * middle[0]


def test_floor_color_follows_its_keyed_base_color(baked, summary_of):
    """Gray in frame 1 (white light on gray: R = G), keyed to red (0.8, 0.1, 0.1) in frame 10; the
    walls pick up the red by reflection."""
    objects = summary_of(baked("animated_material", *blender_run.DRAFT).output)["objects"]
    floor, room = objects["Floor"]["radiosity"], objects["Room"]["radiosity"]
    floor_ratios = [ratio(floor[frame_name(f)]["mean"]) for f in range(1, 11)]
    assert floor_ratios[0] == pytest.approx(1.0, rel=1e-3)
    assert floor_ratios[-1] > 0.8 / 0.1
    assert floor_ratios == sorted(floor_ratios)
    assert ratio(room[frame_name(1)]["mean"]) == pytest.approx(1.0, rel=1e-3)
    assert ratio(room[frame_name(10)]["mean"]) > 1.05
