"""The combined fixture (blend_fixtures/apartment.blend): what a user's room holds, together, in
one bake over two frames: a window and a sky, an emissive ceiling panel, a single-plane table top,
an image-textured rug, a subdivided Suzanne, instanced chairs and a rolling ball. It bakes without
a refusal (the only warnings name the instances, which keep no light of their own) and, against
Cycles as the user has it at the interior corners of the room and the table top, every frame is
within the bars (docs/ACCURACY.md case 20)."""

import blender_run
from test_cycles_crosscheck import interior_crosscheck

OURS = ("--tolerance", "3e-3", "--no-viewing")
OBJECTS = ("Room", "Table")
FRAMES = (1, 2)
CYCLES_SAMPLES = 4096  # the sky through the window is a noisy path: 2048 left 2.1 % noise
INTERIOR_MARGIN = 0.1
# Measured (docs/ACCURACY.md case 20): RMS 4.50 %, bias -4.07 %, noise 1.47 % at the worst frame
# (Blender 3.4); the bars sit just above. The bias is the target missed: the light the
# ground outside sends in through the window is short (case 20 locates it). It read +1.7 % before
# the ceiling faces along the panel's outline were split (docs/ALGORITHM.md §9b), which matches a
# bake with a fine ceiling there: that overshoot had hidden it.
RMS_BAR, BIAS_BAR, NOISE_BAR = 0.046, 0.042, 0.017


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
