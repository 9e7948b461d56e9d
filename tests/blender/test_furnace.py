"""A closed room where every face emits E = 1 and reflects rho = 0.5 reads E / (1 - rho) = 2, with
every face shooting alone and with the faces of each wall shooting together as patches."""

import pytest

EXACT = 1.0 / (1.0 - 0.5)


@pytest.mark.parametrize("patch_faces", ["1", "64"])
@pytest.mark.parametrize("frame", [1, 2])
def test_furnace_reads_e_over_one_minus_rho_on_every_corner(baked, summary_of, frame, patch_faces):
    bake = baked("furnace", "--tolerance", "1e-5", "--patch-faces", patch_faces)
    values = summary_of(bake.output)["objects"]["Furnace"]["radiosity"][f"radiosity_{frame:04d}"]
    assert values["finite"]
    for low, high in zip(values["min"], values["max"]):
        assert low == pytest.approx(EXACT, rel=0.01) and high == pytest.approx(EXACT, rel=0.01), values


def test_patches_need_far_fewer_shots(baked):
    alone = baked("furnace", "--tolerance", "1e-5", "--patch-faces", "1").stats["shots"]
    together = baked("furnace", "--tolerance", "1e-5", "--patch-faces", "64").stats["shots"]
    assert together * 4 < alone, (together, alone)
