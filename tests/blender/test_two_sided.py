"""Open surfaces have two sides, as in Cycles: a single plane receives and reflects on its back, and
an emissive plane emits from both sides (tests/blender/scripts/two_sided_planes.py). Lit only
through those backs, with nothing else in view, each corner reads exactly albedo x emission x the
point-to-square form factor. Closed meshes keep one side: their inside never sees light."""

import math

import numpy as np
import pytest

import blender_run


def corner_rectangle_form_factor(a, b):
    """From a point to a parallel a x b rectangle one unit away with a corner straight above it."""
    sa, sb = math.sqrt(1.0 + a * a), math.sqrt(1.0 + b * b)
    return (a / sa * math.atan(b / sa) + b / sb * math.atan(a / sb)) / (2.0 * math.pi)


def unit_square_form_factor(x, y):
    """From the point (x, y) to the unit square centred over the origin one unit away (|x|, |y| <= 0.5)."""
    return sum(corner_rectangle_form_factor(0.5 + sx * x, 0.5 + sy * y) for sx in (-1, 1) for sy in (-1, 1))


@pytest.fixture(scope="module")
def planes():
    return blender_run.run_script("two_sided_planes")


def expected(planes, name):
    scale = planes["albedo"] * planes["emission"]
    return np.array([scale * unit_square_form_factor(x, y) for x, y, _z in planes[name]["positions"]])


def test_a_plane_reflects_the_light_that_reaches_its_back(planes):
    leaf = planes["Leaf"]
    assert leaf["two_sided"]
    back = np.array(leaf["back"]).mean(axis=1)
    assert back == pytest.approx(expected(planes, "Leaf"), rel=0.01)
    # Its front faces empty space but for the cube's faint light.
    assert np.array(leaf["front"]).max() < 1e-3 * back.mean()


def test_an_emissive_plane_emits_from_its_back(planes):
    ceiling = planes["Ceiling"]
    front = np.array(ceiling["front"]).mean(axis=1)
    assert front == pytest.approx(expected(planes, "Ceiling"), rel=0.01)


def test_closed_meshes_keep_one_side(planes):
    cube = planes["Cube"]
    assert not cube["two_sided"] and "back" not in cube
