"""Image-textured colours per face (addon/textures.py) on blend_fixtures/textured.blend: a floor
whose image is red on one half and white on the other.

- Each face reflects its texture's mean over the face: faces inside a half read that half's
  colour exactly (the stored sRGB bytes decoded), the faces where the halves meet (and, with the
  image repeating, at its u = 0 / 1 edge) a blend between them.
- The light that leaves the floor is placed by its colours: against Cycles as the user has it
  (accuracy case 18, docs/ACCURACY.md), the walls and ceiling at interior corners match, and a
  bake that gives every face the image's average colour (what the add-on did before) does not.
- The display multiplies the texture per pixel by the incoming light the bake also stores for a
  textured mesh (accuracy case 19): on a checker of single red and white texels, whose faces all
  have the same mean, a Cycles render of the baked file shows the checker texel by texel as
  Cycles renders the unbaked file, where the faces' means alone (the display before) do not.
"""

import numpy as np
import pytest

import blender_run
import stored_cycles
from stored_cycles import cycles_bake
from test_modifiers import stored


def decoded(byte):
    value = byte / 255.0
    return value / 12.92 if value <= 0.04045 else ((value + 0.055) / 1.055) ** 2.4


RED = [decoded(204), decoded(26), decoded(26)]  # make_textured.py's (0.8, 0.1, 0.1) as stored bytes
WHITE = [decoded(204)] * 3


@pytest.fixture(scope="module")
def faces():
    result = blender_run.run_script("textured_faces", blend=blender_run.FIXTURES / "textured.blend")
    return np.array(result["centres"]), np.array(result["reflectance"]), result["warnings"]


def test_each_face_reflects_its_texture_mean(faces):
    centres, reflectance, warnings = faces
    x = centres[:, 0]
    inside_red, inside_white = (x > -1.7) & (x < -0.3), (x > 0.3) & (x < 1.7)
    assert inside_red.sum() == inside_white.sum() == 6 * 16
    assert reflectance[inside_red] == pytest.approx(np.broadcast_to(RED, (96, 3)), abs=1e-6)
    assert reflectance[inside_white] == pytest.approx(np.broadcast_to(WHITE, (96, 3)), abs=1e-6)
    for edge in (np.abs(x + 0.125) < 0.01, np.abs(x + 1.875) < 0.01):  # beside the white half / the image's edge
        assert np.all(reflectance[edge][:, 1] > RED[1] * 1.2) and np.all(reflectance[edge][:, 1] < WHITE[1] * 0.2)
    assert not any("'RugImage'" in w for w in warnings), warnings  # read per face: nothing left out


OURS = ("--tolerance", "1e-3", "--no-viewing")
CYCLES_SAMPLES = 2048
INTERIOR_MARGIN = 0.125  # half a face of the room
# Measured (docs/ACCURACY.md case 18: per face RMS 2.00 %, bias -1.52 %; the image
# average RMS 6.52 %): the bar sits above the per-face bake's error and well below the image
# average's, so a return to the average fails.
RMS_BAR, BIAS_BAR = 0.025, 0.02
NOISE_BAR = 0.015


def test_the_floor_lights_the_room_with_the_colours_where_they_lie(tmp_path):
    source = blender_run.copy_fixture("textured", tmp_path)
    averaged = tmp_path / "averaged.blend"
    blender_run.run_script("texture_through_mapping", "Rug", averaged, blend=source)
    baked, baked_average = tmp_path / "textured_baked.blend", tmp_path / "averaged_baked.blend"
    blender_run.check(blender_run.bake(source, "--output", baked, *OURS))
    blender_run.check(blender_run.bake(averaged, "--output", baked_average, *OURS))
    runs = stored_cycles.reference("textured", ("Room",), (1,), CYCLES_SAMPLES, INTERIOR_MARGIN, tmp_path)
    interior = runs[0][2][("Room", "interior")]
    references = [values["Room"][0][interior] for values, _, _ in runs]
    figures = {}
    for label, blend in (("per face", baked), ("image average", baked_average)):
        _report, values = stored(blend, tmp_path)
        figures[label] = cycles_bake.figures(values["Room/radiosity_0001"][interior], references)
        print("textured room, %s: %d interior corners, relative RMS %.2f %%, bias %+.2f %%, Cycles noise %.2f %%"
              % (label, interior.sum(), 100 * figures[label][0], 100 * figures[label][1], 100 * figures[label][2]))
    relative_rms, bias, noise = figures["per face"]
    assert noise <= NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
    assert relative_rms <= RMS_BAR and abs(bias) <= BIAS_BAR, figures
    assert figures["image average"][0] > RMS_BAR, figures


CHECKER_TEXELS = 64          # checker_rug.py's image: 64 x 32 texels over the 4 x 4 m rug
RENDER_SIZE = 2 * CHECKER_TEXELS  # two pixels a texel column
REFERENCE_SAMPLES = 512
POINT_FILTER = 0.01          # each pixel sampled at its centre: texels do not blur into each other
# Measured (docs/ACCURACY.md case 19): per texel RMS 1.93 %, bias -1.68 %, the faces' means alone
# RMS 45.5 %; Cycles' noise at 512 samples 0.90 %.
TEXEL_RMS_BAR, TEXEL_BIAS_BAR, TEXEL_NOISE_BAR = 0.03, 0.025, 0.015


def rug_render(blend, folder, tag, samples=1, reference="plain", seed=0, texture="on"):
    """The rug from above, per texel (2 x 2 pixels) and channel, away from the rug's edge."""
    result = blender_run.run_script("rug_render", RENDER_SIZE, samples, POINT_FILTER, reference, seed, texture,
                                    folder / f"{tag}.exr", blend=blend)
    pixels = np.array(result["rgb"]).reshape(RENDER_SIZE, RENDER_SIZE, 3)
    texels = pixels.reshape(CHECKER_TEXELS, 2, CHECKER_TEXELS, 2, 3).mean(axis=(1, 3))
    return texels[2:-2, 2:-2]


def test_the_display_multiplies_the_texture_per_pixel(tmp_path):
    source = blender_run.copy_fixture("textured", tmp_path)
    checker, baked = tmp_path / "checker.blend", tmp_path / "checker_baked.blend"
    blender_run.run_script("checker_rug", checker, blend=source)
    blender_run.check(blender_run.bake(checker, "--output", baked, *OURS))

    layers = blender_run.run_script("rug_layers", blend=baked)
    rug, room = layers["objects"]["Rug"], layers["objects"]["Room"]
    assert {"radiosity_light", "radiosity_light_0001"} <= set(rug["attributes"]) and rug["incoming_light"]
    assert not any(name.startswith("radiosity_light") for name in room["attributes"]) and not room["incoming_light"]
    assert layers["texture_links"] == ["ShaderNodeTexImage"] and layers["uses_texture"] == 1.0
    radiance, incoming = (np.array(layers[key]).reshape(-1, 3) for key in ("radiance", "incoming"))
    reflectance = np.array(layers["reflectance"])[layers["corner_face"]]
    assert radiance == pytest.approx(reflectance * incoming, rel=1e-5, abs=1e-7)  # the Rug emits nothing
    assert incoming.min() > 0

    shown = rug_render(baked, tmp_path, "baked")
    means_only = rug_render(baked, tmp_path, "means", texture="off")
    references = [rug_render(checker, tmp_path, f"cycles_{seed}", REFERENCE_SAMPLES, "reference", seed)
                  for seed in (0, 1)]
    red = (np.add.outer(np.arange(CHECKER_TEXELS // 2), np.arange(CHECKER_TEXELS)) % 2 == 1)  # checker_rug's rows
    red = np.repeat(red, 2, axis=0)[2:-2, 2:-2]  # 32 texel rows drawn over 64 pixel-pair rows
    green_ratio = np.median(shown[red][:, 1]) / np.median(shown[~red][:, 1])
    assert green_ratio == pytest.approx(RED[1] / WHITE[1], rel=0.1), "the checker is not in the display"
    figures = {label: cycles_bake.figures(values, references)
               for label, values in (("texture per pixel", shown), ("face means", means_only))}
    for label, (relative_rms, bias, noise) in figures.items():
        print("checker rug, %s: %d texels, relative RMS %.2f %%, bias %+.2f %%, Cycles noise %.2f %%"
              % (label, red.size, 100 * relative_rms, 100 * bias, 100 * noise))
    relative_rms, bias, noise = figures["texture per pixel"]
    assert noise <= TEXEL_NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
    assert relative_rms <= TEXEL_RMS_BAR and abs(bias) <= TEXEL_BIAS_BAR, figures
    assert figures["face means"][0] > 10 * TEXEL_RMS_BAR, figures
