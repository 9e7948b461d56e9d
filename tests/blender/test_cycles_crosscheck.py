"""Accuracy case 12 (docs/ACCURACY.md), Cycles cross-check: a converged bake of the Cornell room
(blend_fixtures/cornell.blend) against Cycles baked at the same corners by tools/cycles_bake.py
(path tracing, 32 diffuse bounces, adaptive sampling and clamping off, Principled BSDFs rewired to
a Lambertian Diffuse BSDF, both sides of every surface as Cycles has them), at interior corners: those no surface outside their own
face's plane comes within INTERIOR_MARGIN of (half a face of the fixture: room edges, box contacts
and the ceiling next to the lamp are left out, where Cycles shades exactly at the vertex and
libanimrad inside the face).

Figures, over every interior corner value (RGB) of Room, ShortBox and TallBox, with the reference
the mean of two Cycles seeds: relative RMS = |ours - ref| / |ref| (2-norms), bias =
sum(ours - ref) / sum(ref); the reference's own noise is |seed0 - seed1| / |ref| / 2 (the RMS error
of the mean of two seeds)."""

import numpy as np

import blender_run
import stored_cycles
from stored_cycles import cycles_bake

OBJECTS = ("Room", "ShortBox", "TallBox")
INTERIOR_MARGIN = 0.05  # make_cornell.py: faces of 0.1
OURS = ("--tolerance", "1e-3", "--no-viewing")  # 16 visibility samples (the default)
CYCLES_SAMPLES = 2048  # Cycles with both sides: the lamp's back lights a 2 cm gap, a noisy path
# Measured RMS 1.84 %, bias +0.06 %, Cycles' noise 1.76 % (docs/ACCURACY.md case 12). Before the
# ceiling faces straddling the lamp's outline, 2 cm over its back, were split (docs/ALGORITHM.md §9b)
# they passed on too much of its light: RMS 6.8 %, bias +6.4 %. The bars sit just above.
RMS_BAR, BIAS_BAR = 0.025, 0.01
NOISE_BAR = 0.02  # the reference must be well below the RMS bar for the comparison to mean anything


def interior_crosscheck(fixture, baked, folder, objects, frames, samples, margin, lambertian=False):
    """Cycles as the user has it (stored_cycles.reference: blend_fixtures/FIXTURE.blend, two seeds)
    against the bake stored in baked, at the objects' interior corners (margin): per frame,
    (frame, corners, relative RMS, bias, Cycles noise) from cycles_bake.figures; and the bake's
    values per (object, attribute), and the interior masks per object."""
    attributes = ["radiosity_%04d" % frame for frame in frames]
    runs = stored_cycles.reference(fixture, objects, frames, samples, margin, folder, lambertian)
    assert all(run_frames == list(frames) for _, run_frames, _ in runs)
    interior = {name: runs[0][2][(name, "interior")] for name in objects}
    blender_run.run_script("corner_attributes", ",".join(objects), ",".join(attributes), folder / "ours.npz",
                           blend=baked)
    _, _, ours_stored = cycles_bake.load(folder / "ours.npz")
    figures = []
    for index, attribute in enumerate(attributes):
        ours = np.concatenate([ours_stored[(name, attribute)][interior[name]] for name in objects])
        references = [np.concatenate([values[name][index][interior[name]] for name in objects])
                      for values, _, _ in runs]
        figures.append((frames[index], len(ours), *cycles_bake.figures(ours, references)))
    return figures, ours_stored, interior


def test_converged_cornell_bake_matches_cycles_at_interior_corners(tmp_path):
    baked = tmp_path / "cornell_baked.blend"
    blender_run.check(blender_run.bake(blender_run.copy_fixture("cornell", tmp_path), "--output", baked, *OURS))
    [(_frame, count, relative_rms, bias, noise)], _ours, interior = interior_crosscheck(
        "cornell", baked, tmp_path, OBJECTS, (1,), CYCLES_SAMPLES, INTERIOR_MARGIN, lambertian=True)
    for name, mask in interior.items():
        assert mask.mean() > 0.5, f"{name}: only {mask.sum()} of {mask.size} corners are interior"
    print(f"Cycles cross-check: {count} interior corners, relative RMS {100 * relative_rms:.2f} %, "
          f"bias {100 * bias:+.2f} %, Cycles noise {100 * noise:.2f} % ({CYCLES_SAMPLES} samples, 2 seeds)")
    assert noise <= NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
    assert relative_rms <= RMS_BAR, f"relative RMS {100 * relative_rms:.2f} %, bias {100 * bias:+.2f} %"
    assert abs(bias) <= BIAS_BAR, f"bias {100 * bias:+.2f} %, relative RMS {100 * relative_rms:.2f} %"
