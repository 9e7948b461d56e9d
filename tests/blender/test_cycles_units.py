"""Units agree with Cycles: a Lambertian plane under each kind of source, baked by Cycles
(DIFFUSE direct + indirect + color into vertex colors) and by us, within 2 % at interior corners."""

import pytest

import blender_run

# Point, spot and sun light are noise-free in a vertex bake; for area sources 2048 samples (adaptive
# sampling off) leave Cycles within 0.15 % of the exact point-to-polygon answer.
CYCLES_SAMPLES = {"point": 64, "spot": 64, "sun": 64, "area": 2048, "panel": 2048}
TOLERANCE = 0.02
SIGNIFICANT = 0.05  # corners below this fraction of the brightest (outside a spot's cone) are skipped


@pytest.mark.parametrize("kind", sorted(CYCLES_SAMPLES))
def test_plane_radiance_matches_a_cycles_bake(tmp_path, kind):
    scene = tmp_path / f"{kind}.blend"
    blender_run.run_script("cycles_reference", kind, CYCLES_SAMPLES[kind], scene)
    ours = tmp_path / f"{kind}_baked.blend"
    blender_run.check(blender_run.bake(scene, "--output", ours, "--samples", "256", "--tolerance", "1e-4"))
    corners = blender_run.run_script("interior_corner_values", "Plane", "cycles_reference", "radiosity_0001",
                                     blend=ours)
    reference, baked = corners["values"]["cycles_reference"], corners["values"]["radiosity_0001"]
    assert len(reference) == len(baked) == 4 * 9 * 9
    brightest = max(max(rgb) for rgb in reference)
    errors = sorted(((abs(got[c] / expected[c] - 1.0), corner, c, expected[c], got[c])
                     for corner, expected, got in zip(corners["corners"], reference, baked)
                     for c in range(3) if expected[c] >= SIGNIFICANT * brightest), reverse=True)
    assert len(errors) >= 3 * 20, "too few lit corners to compare"
    mean_ratio = sum(got / expected for _, _, _, expected, got in errors) / len(errors)
    assert errors[0][0] <= TOLERANCE, (
        f"{kind}: mean ours/Cycles {mean_ratio:.4f}; worst (relative error, corner, channel, Cycles, ours): "
        f"{errors[:5]}")
