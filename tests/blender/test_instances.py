"""Instances (blend_fixtures/instances.blend: collection instances of an excluded collection, one of
them moving, and Geometry Nodes instances) light and shadow the scene like objects of their own,
keep no results (their data is shared), and are named in a warning."""

import numpy as np
import pytest

import blender_run
from test_modifiers import stored

WARNED = ["CrateLeft", "CrateRight", "Studs"]


def room_values(blend, folder):
    _report, values = stored(blend, folder)
    return {name: value for name, value in values.items() if name.startswith("Room/")}


def test_instances_take_part_and_are_named(baked):
    bake = baked("instances", *blender_run.DRAFT)
    objects = bake.stats["objects"]
    instances = sorted(name for name, entry in objects.items() if not entry["attributes"])
    assert instances == ["CrateLeft: instance 1 (Crate)", "CrateRight: instance 1 (Crate)"] + \
        ["Studs: instance %d (Studs)" % n for n in range(1, 5)]
    assert [objects[name]["faces"] for name in instances] == [66, 66, 6, 6, 6, 6]
    assert objects["CrateRight: instance 1 (Crate)"]["dynamic"]
    assert not objects["CrateLeft: instance 1 (Crate)"]["dynamic"]
    for name in WARNED:
        assert any(f"object '{name}': its instances" in warning for warning in bake.stats["warnings"]), name
    assert not any("no faces" in warning for warning in bake.stats["warnings"]), bake.stats["warnings"]


def bake_made_real(bake, which, folder):
    real = folder / f"real_{which}.blend"
    made = blender_run.run_script("make_instances_real", 1, which, real, blend=bake.source)
    real_baked = folder / f"real_{which}_baked.blend"
    blender_run.check(blender_run.bake(real, "--output", real_baked, *blender_run.DRAFT, "--frames", "1:1"))
    return made, room_values(real_baked, folder)


def test_collection_instances_light_the_room_as_real_objects_would(baked, tmp_path):
    """One frame (the made-real copies keep only that frame). The real copies come in the same order
    as the instances, so the solve is the same: bitwise the same room."""
    bake = baked("instances", *blender_run.DRAFT, "--frames", "1:1")
    made, with_real = bake_made_real(bake, "collections", tmp_path)
    assert made["instancers"] == ["CrateLeft", "CrateRight"]
    with_instances = room_values(bake.output, tmp_path)
    assert sorted(with_instances) == sorted(with_real) == ["Room/radiosity_0001", "Room/radiosity_back_0001"]
    for name in with_instances:
        assert np.array_equal(with_instances[name], with_real[name]), name


def test_geometry_nodes_instances_light_the_room_as_real_geometry_would(baked, tmp_path):
    """Realized, the four studs are one mesh instead of four: the same surfaces, sampled in another
    order, so the room agrees within the sampling noise. Measured on the room's front: means 0.07 %
    apart, largest difference 0.18 % of the brightest value; without the studs, 0.64 % and 0.93 %."""
    bake = baked("instances", *blender_run.DRAFT, "--frames", "1:1")
    made, with_real = bake_made_real(bake, "all", tmp_path)
    assert made["instancers"] == WARNED
    with_instances = room_values(bake.output, tmp_path)
    for name in with_instances:
        assert with_instances[name].mean() == pytest.approx(with_real[name].mean(), rel=3e-3), name
        assert np.abs(with_instances[name] - with_real[name]).max() <= 5e-3 * with_real[name].max(), name


def test_a_moving_instance_moves_its_shadow(baked, tmp_path):
    values = room_values(baked("instances", *blender_run.DRAFT).output, tmp_path)
    assert not np.allclose(values["Room/radiosity_0001"], values["Room/radiosity_0002"], rtol=1e-3)
