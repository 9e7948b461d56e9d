"""Parts linked from a library (blend_fixtures/linked.blend and linked_library.blend beside it):
- a local object whose mesh is the library's bakes, its light kept beside the mesh (a carrier the
  display modifier reads), bitwise what it bakes with everything made local; the linked mesh
  gains nothing;
- an object linked as it is lights and shadows the bake (the crate reads as when it is local) and
  keeps no light; each is named in a warning, and the bake is not refused;
- Remove Bake takes the carrier and the modifier away again.
"""

import shutil

import blender_run

OURS = ("--tolerance", "1e-3", "--threads", "1", "--no-viewing")


def copy_pair(folder):
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(blender_run.FIXTURES / "linked_library.blend", folder / "linked_library.blend")
    return blender_run.copy_fixture("linked", folder)


def test_linked_parts_bake_as_local_ones_and_their_bake_is_kept_beside_them(tmp_path):
    source = copy_pair(tmp_path)
    baked = tmp_path / "linked_baked.blend"
    process = blender_run.check(blender_run.bake(source, "--output", baked, *OURS))
    warnings = [line for line in process.stdout.splitlines() + process.stderr.splitlines() if "warning" in line]
    assert any("'Crate'" in w and "linked from" in w for w in warnings), warnings
    assert any("'Shelf' is linked from" in w for w in warnings), warnings
    result = blender_run.run_script("linked_parts", "inspect", blend=baked)

    local = tmp_path / "local.blend"
    made = blender_run.run_script("linked_parts", "make-local", str(local), blend=source)
    assert made["linked"] == [], made
    local_baked = tmp_path / "local_baked.blend"
    blender_run.check(blender_run.bake(local, "--output", local_baked, *OURS))
    reference = blender_run.run_script("linked_parts", "inspect", blend=local_baked)

    crate, shelf = result["baked"]["objects"]["Crate"], result["baked"]["objects"]["Shelf"]
    assert crate["baked"] and crate["linked_mesh"] and crate["carrier"] == "Crate Radiosity", crate
    assert not any(name.startswith("radiosity") for name in crate["mesh_attributes"]), crate["mesh_attributes"]
    assert crate["radiosity_0001"] == reference["baked"]["objects"]["Crate"]["radiosity_0001"]
    assert result["baked"]["objects"]["Room"]["radiosity_0001"] == reference["baked"]["objects"]["Room"]["radiosity_0001"]
    assert not shelf["baked"] and shelf["radiosity_0001"] is None, shelf
    assert max(crate["radiosity_0001"]) > 0.0

    removed = result["removed"]
    # The room, its lamp and the crate held a bake.
    assert result["removed_count"] == 3 and removed["carriers"] == [] and not removed["file_has_bake"], removed
    assert removed["objects"]["Crate"]["mesh_attributes"] == crate["mesh_attributes"]
