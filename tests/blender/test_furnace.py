"""A closed room where every face emits E = 1 and reflects rho = 0.5 reads E / (1 - rho) = 2, with
the shooting patches the library chooses (its own tests, tests/c/test_solver_furnace.c, cover
each patch size)."""

import pytest

EXACT = 1.0 / (1.0 - 0.5)


@pytest.mark.parametrize("frame", [1, 2])
def test_furnace_reads_e_over_one_minus_rho_on_every_corner(baked, summary_of, frame):
    bake = baked("furnace", "--tolerance", "1e-5")
    values = summary_of(bake.output)["objects"]["Furnace"]["radiosity"][f"radiosity_{frame:04d}"]
    assert values["finite"]
    for low, high in zip(values["min"], values["max"]):
        assert low == pytest.approx(EXACT, rel=0.01) and high == pytest.approx(EXACT, rel=0.01), values
