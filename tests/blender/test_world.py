"""The world lights the bake as it lights Cycles (addon/world.py): accuracy cases 16 and 17
(docs/ACCURACY.md).

- Exact: an open plane, tilted, under a uniform world of radiance L reads albedo x L on both sides,
  within the direction set's quadrature error (0.02 %), in every frame of an animated strength.
- Against Cycles as the user has it (tools/cycles_bake.py, Diffuse BSDF fixtures, nothing
  rewired): blend_fixtures/sky_room.blend (a room lit by a uniform sky through a window, and the
  ground outside) and blend_fixtures/environment.blend (an open scene under a rotated environment
  image), at interior corners, converged bakes.
- A world Cycles renders (addon/world_render.py): a uniform one reads as when read node by node;
  a Sky Texture's sky and sun disc light an open plane as they light it in Cycles (its diffuse
  bake), in each frame of a climbing sun; blend_fixtures/sun_room.blend (the sky room under a Sky
  Texture whose sun shines in through the window) against Cycles at interior corners. Rendering
  leaves no data-block behind but Blender's Render Result.
- A world the bake cannot read is left out with a warning naming it; one whose Diffuse ray
  visibility is off gives no light, as in Cycles; a scene lit by its world alone bakes.
"""

import numpy as np
import pytest

import blender_run
from test_cycles_crosscheck import interior_crosscheck

QUADRATURE = 3e-4  # addon/world.py: 2048 directions sum to pi within 0.02 % over any hemisphere
RENDERED = 5e-4    # measured 1.3e-4: the rendered image's pixels binned into the directions' cells
SKY_AGAINST_CYCLES = 3e-3  # measured 0.02 % and 0.07 % (Cycles' noise at 512 samples about 0.1 %)
# Converged on the compared corners: at 1e-4 the sky room's solve itself was 0.48 % short on the
# room, lit through its window by the sky-lit ground (docs/ALGORITHM.md §11, Limits).
OURS = ("--tolerance", "1e-5", "--no-viewing")
INTERIOR_MARGIN = 0.1
# Measured (docs/ACCURACY.md): the bars sit just above, so any further error fails. The room, lit
# through its window, needs the most samples for Cycles' noise to stay below 1 %.
CASES = {
    "sky_room": {"objects": ("Room", "Block", "Ground"), "frames": (1, 2), "samples": 4096,
                 "rms": 0.015, "bias": 0.005},
    "environment": {"objects": ("Ground", "Cube"), "frames": (1,), "samples": 1024, "rms": 0.005, "bias": 0.002},
    "sun_room": {"objects": ("Room", "Block", "Ground"), "frames": (1, 2), "samples": 4096,
                 "rms": 0.025, "bias": 0.009},
}
DOUBLES = {"sky_room"}  # its sky's strength doubles from frame 1 to 2: so does every value
NOISE_BAR = 0.012


def test_a_uniform_world_gives_an_open_plane_albedo_times_its_radiance_on_both_sides():
    result = blender_run.run_script("world_light", "uniform")
    for frame, strength in enumerate(result["strengths"]):
        expected = result["albedo"] * strength * np.array(result["color"])
        for side in ("front", "back"):
            values = np.array(result[side][frame])
            assert values == pytest.approx(np.broadcast_to(expected, values.shape), rel=QUADRATURE), (side, frame)


def test_a_uniform_world_cycles_renders_reads_as_the_one_read_node_by_node():
    result = blender_run.run_script("world_light", "rendered")
    assert not result["warnings"], result["warnings"]
    for frame, strength in enumerate(result["strengths"]):
        expected = result["albedo"] * strength * np.array(result["color"])
        for side in ("front", "back"):
            values = np.array(result[side][frame])
            assert values == pytest.approx(np.broadcast_to(expected, values.shape), rel=RENDERED), (side, frame)
    result["after"]["images"] = [name for name in result["after"]["images"] if name != "Render Result"]
    assert result["after"] == result["before"]


def test_a_sky_texture_and_its_sun_light_an_open_plane_as_in_cycles():
    result = blender_run.run_script("world_light", "sky")
    assert not result["warnings"], result["warnings"]
    for frame in result["frames"]:
        assert frame["ours"] == pytest.approx(frame["cycles"], rel=SKY_AGAINST_CYCLES), frame
    first, second = (np.array(frame["ours"]) for frame in result["frames"])
    assert second[2] > 1.2 * first[2]  # the higher sun: bluer and brighter


def test_a_world_the_bake_cannot_read_is_left_out_with_a_warning():
    cases = blender_run.run_script("world_light", "left-out")
    for name in ("light path",):
        warnings = [w for w in cases[name]["warnings"] if "world 'Sky'" in w]
        assert len(warnings) == 1 and "left out of the bake" in warnings[0], (name, cases[name]["warnings"])
    off = cases["diffuse rays off"]
    assert not [w for w in off["warnings"] if "world" in w], off["warnings"]
    # Left out means the lamp alone: every case reads the same.
    means = {name: case["mean"] for name, case in cases.items()}
    assert max(means.values()) == pytest.approx(min(means.values()), rel=1e-6), means


def test_a_scene_lit_by_its_world_alone_bakes():
    result = blender_run.run_script("world_light", "world-only")
    assert result["mean"] > 0.0 and not result["warnings"], result


@pytest.mark.parametrize("fixture", sorted(CASES))
def test_world_light_matches_cycles_at_interior_corners(tmp_path, fixture):
    case = CASES[fixture]
    baked = tmp_path / f"{fixture}_baked.blend"
    blender_run.check(blender_run.bake(blender_run.copy_fixture(fixture, tmp_path), "--output", baked, *OURS))
    figures, ours, _interior = interior_crosscheck(fixture, baked, tmp_path, case["objects"], case["frames"],
                                                   case["samples"], INTERIOR_MARGIN)
    for frame, count, relative_rms, bias, noise in figures:
        print(f"{fixture} frame {frame}: {count} interior corners, relative RMS "
              f"{100 * relative_rms:.2f} %, bias {100 * bias:+.2f} %, Cycles noise {100 * noise:.2f} %")
        assert noise <= NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
        assert relative_rms <= case["rms"], f"relative RMS {100 * relative_rms:.2f} %, bias {100 * bias:+.2f} %"
        assert abs(bias) <= case["bias"], f"bias {100 * bias:+.2f} %, relative RMS {100 * relative_rms:.2f} %"
    if fixture in DOUBLES:
        for name in case["objects"]:
            assert ours[(name, "radiosity_0002")] == pytest.approx(2.0 * ours[(name, "radiosity_0001")], rel=1e-5)
