"""The combined fixture (blend_fixtures/apartment.blend): what a user's room holds, together, in
one bake over two frames: a window and a sky, an emissive ceiling panel, a single-plane table top,
an image-textured rug, a subdivided Suzanne, instanced chairs and a rolling ball. It bakes without
a refusal (the only warnings name the instances, which keep no light of their own) and, against
Cycles as the user has it at the interior corners of the room and the table top, every frame is
within the bars (docs/ACCURACY.md case 20)."""

import blender_run
from test_cycles_crosscheck import interior_crosscheck

# Converged on the compared corners: the stopping rule weighs unshot power against the whole
# scene's, which the sky-lit ground and the room's outside dominate, so at 3e-3 the room's own
# interreflections were still unshot and it read 3.4 % dark (docs/ACCURACY.md case 20).
OURS = ("--tolerance", "1e-4", "--no-viewing")
OBJECTS = ("Room", "Table")
FRAMES = (1, 2)
CYCLES_SAMPLES = 4096  # the sky through the window is a noisy path: 2048 left 2.1 % noise
INTERIOR_MARGIN = 0.1
# Measured (docs/ACCURACY.md case 20): RMS 1.60 %, bias -0.24 %, noise 1.48 % at the worst frame
# (Blender 3.4), within the issue's target (3 % plus Cycles' noise, 1 % bias); the bars sit just above.
RMS_BAR, BIAS_BAR, NOISE_BAR = 0.02, 0.006, 0.017


def test_the_apartment_bakes_every_frame_as_cycles_renders_it(tmp_path):
    baked = tmp_path / "apartment_baked.blend"
    process = blender_run.check(blender_run.bake(blender_run.copy_fixture("apartment", tmp_path), "--output", baked,
                                                 *OURS))
    warnings = [line for line in process.stdout.splitlines() + process.stderr.splitlines()
                if line.startswith("warning:")]
    assert len(warnings) == 2 and all("'Chair" in w and "instances" in w for w in warnings), warnings
    figures, _ours, _interior = interior_crosscheck("apartment", baked, tmp_path, OBJECTS, FRAMES, CYCLES_SAMPLES,
                                                    INTERIOR_MARGIN)
    for frame, count, relative_rms, bias, noise in figures:
        print(f"apartment frame {frame}: {count} interior corners, relative RMS {100 * relative_rms:.2f} %, "
              f"bias {100 * bias:+.2f} %, Cycles noise {100 * noise:.2f} %")
        assert noise <= NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
        assert relative_rms <= RMS_BAR and abs(bias) <= BIAS_BAR, figures
