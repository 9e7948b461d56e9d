"""A room made from a scaled default cube has its faces pointing out: Cycles lights it (both
sides), the bake cannot (only a face's front takes light), so the bake says so, naming the object,
instead of writing a black room that looks converged."""

import blender_run


def test_a_closed_mesh_facing_out_around_the_light_is_named():
    warnings = blender_run.run_script("inside_out_room")
    assert len(warnings["outward"]) == 1 and "object 'Room'" in warnings["outward"][0], warnings
    assert warnings["flipped"] == [], "a room facing in is what the bake needs"
    assert warnings["sphere"] == [], "an emitter is not inside itself"
