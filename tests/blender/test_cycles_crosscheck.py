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

import sys

import numpy as np

import blender_run

sys.path.insert(0, str(blender_run.REPO / "tools"))
import cycles_bake  # noqa: E402  (load() needs numpy only)

OBJECTS = ("Room", "ShortBox", "TallBox")
ATTRIBUTE = "radiosity_0001"
INTERIOR_MARGIN = 0.05  # make_cornell.py: faces of 0.1
OURS = ("--tolerance", "1e-3", "--no-viewing")  # 16 visibility samples (the default)
CYCLES_SAMPLES = 2048  # Cycles with both sides: the lamp's back lights a 2 cm gap, a noisy path
SEEDS = (0, 1)
# Against Cycles with both sides the lamp's back, 2 cm under the ceiling, lights ceiling faces that
# straddle its outline, and they pass on too much of it (docs/ALGORITHM.md §2a): measured RMS 7.0 %,
# bias +6.4 %. The bars sit just above, so any further error fails.
RMS_BAR, BIAS_BAR = 0.08, 0.075
NOISE_BAR = 0.02  # the reference must be well below the RMS bar for the comparison to mean anything


def interior_crosscheck(baked, folder, objects, frames, samples, margin):
    """Cycles as the user has it (tools/cycles_bake.py, materials as authored, two seeds) against the
    bake stored in baked, at the objects' interior corners (margin): per frame, (frame, corners,
    relative RMS, bias, Cycles noise) from cycles_bake.figures; and the bake's values per
    (object, attribute)."""
    attributes = ["radiosity_%04d" % frame for frame in frames]
    runs = []
    for seed in SEEDS:
        output = folder / f"cycles_{seed}.npz"
        blender_run.check(blender_run.blender(
            "-P", blender_run.REPO / "tools" / "cycles_bake.py", "--", "--objects", ",".join(objects),
            "--frames", "%d:%d" % (frames[0], frames[-1]), "--samples", samples, "--seed", seed,
            "--keep-principled", "--interior-margin", margin, "--attributes", ",".join(attributes),
            "--output", output, blend=baked))
        runs.append(cycles_bake.load(output))
    extras = runs[0][2]
    figures = []
    for index, attribute in enumerate(attributes):
        ours = np.concatenate([extras[(name, attribute)][extras[(name, "interior")]] for name in objects])
        references = [np.concatenate([values[name][index][extras[(name, "interior")]] for name in objects])
                      for values, _, _ in runs]
        figures.append((frames[index], len(ours), *cycles_bake.figures(ours, references)))
    return figures, {(name, attribute): extras[(name, attribute)] for name in objects for attribute in attributes}


def cycles_bake_run(blend, seed, output):
    return blender_run.check(blender_run.blender(
        "-P", blender_run.REPO / "tools" / "cycles_bake.py", "--", "--objects", ",".join(OBJECTS),
        "--samples", CYCLES_SAMPLES, "--seed", seed, "--interior-margin", INTERIOR_MARGIN,
        "--attributes", ATTRIBUTE, "--output", output, blend=blend))


def test_converged_cornell_bake_matches_cycles_at_interior_corners(tmp_path):
    source = blender_run.copy_fixture("cornell", tmp_path)
    baked = tmp_path / "cornell_baked.blend"
    blender_run.check(blender_run.bake(source, "--output", baked, *OURS))
    runs = []
    for seed in SEEDS:
        cycles_bake_run(baked, seed, tmp_path / f"cycles_{seed}.npz")
        runs.append(cycles_bake.load(tmp_path / f"cycles_{seed}.npz"))
    extras = runs[0][2]  # the interior masks and our attribute (the same file for both seeds)
    interior = {name: extras[(name, "interior")] for name in OBJECTS}
    for name, mask in interior.items():
        assert mask.mean() > 0.5, f"{name}: only {mask.sum()} of {mask.size} corners are interior"
    assert all(frames == [1] for _, frames, _ in runs)
    ours = np.concatenate([extras[(name, ATTRIBUTE)][interior[name]] for name in OBJECTS])
    references = [np.concatenate([values[name][0][interior[name]] for name in OBJECTS]) for values, _, _ in runs]
    relative_rms, bias, noise = cycles_bake.figures(ours, references)
    print(f"Cycles cross-check: {len(ours)} interior corners, relative RMS {100 * relative_rms:.2f} %, "
          f"bias {100 * bias:+.2f} %, Cycles noise {100 * noise:.2f} % ({CYCLES_SAMPLES} samples, 2 seeds)")
    assert noise <= NOISE_BAR, f"the Cycles reference is too noisy: {100 * noise:.2f} %"
    assert relative_rms <= RMS_BAR, f"relative RMS {100 * relative_rms:.2f} %, bias {100 * bias:+.2f} %"
    assert abs(bias) <= BIAS_BAR, f"bias {100 * bias:+.2f} %, relative RMS {100 * relative_rms:.2f} %"
