"""A cancelled bake changes nothing, also in a file that holds an earlier bake."""

import blender_run


def test_cancelled_bake_leaves_the_scene_as_it_was(baked):
    result = blender_run.run_script("cancelled_bake", blend=baked("cornell", *blender_run.DRAFT).output)
    assert result["cancelled"] is True
    assert result["shots"] >= 1
    assert result["before"]["objects"]["Light"]["attributes"].get("radiosity_0001"), "needs an earlier bake"
    assert result["after"] == result["before"]
