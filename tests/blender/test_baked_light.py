"""The bake shows in the user's own materials (a shared "Radiosity Light" group before each Material
Output): Cycles, Eevee and Solid mode (Workbench) render the same baked light, with the file's own
view transform; objects without a bake keep their look in a shared material; the shared switch
gives back the materials as they were; re-baking never stacks groups; Remove Bake restores the
file. Renders are small EXR images (linear) compared by their pixel means."""

import json
import os
import subprocess

import pytest

import blender_run

SIZE = 64
ENGINES = ("CYCLES", "EEVEE", "WORKBENCH")
# Left out of the engine comparison: the thin emitter is seen edge-on, a one-pixel row 12 times
# brighter than the rest that each engine antialiases its own way. Its bake does not light the
# others in the render (they emit what was baked), so hiding it changes nothing else.
EMITTER = "Light"

needs_gl = pytest.mark.skipif(blender_run.XVFB_RUN is None,
                              reason="xvfb-run is not installed (Debian package xvfb): Eevee needs a display")


def render(blend, engine, folder, switch="on", *hidden, size=SIZE):
    out = folder / f"{blend.stem}_{engine}_{switch}.exr"
    return blender_run.run_script("render_mean", engine, size, switch, out, *hidden, blend=blend,
                                  gl=engine != "CYCLES")


@needs_gl
def test_cycles_eevee_and_solid_mode_render_the_same_bake(baked, tmp_path):
    bake = baked("cornell", *blender_run.DRAFT)
    means = {engine: render(bake.output, engine, tmp_path, "on", EMITTER) for engine in ENGINES}
    unbaked = render(bake.source, "CYCLES", tmp_path, "on", EMITTER)
    for engine, result in means.items():
        assert result["addon_loaded"] is False
        assert result["view_transform"] == unbaked["view_transform"], "the bake must keep the view transform"
        assert result["material_override"] is None
        assert min(result["mean"]) > 0.01, (engine, result["mean"])  # not black
        # Medians: the ceiling above the (hidden) lamp, lit by its back, is far brighter than the rest,
        # and its edges' antialiasing differs by engine (measured: means 0.113 Cycles, 0.104 Workbench).
        # The absolute slack: Workbench's values come in coarse steps in the dark (measured median
        # blue 0.0080 against Cycles' 0.0071).
        assert result["median"] == pytest.approx(means["CYCLES"]["median"], rel=0.03, abs=2e-3), engine
        assert result["mean"] == pytest.approx(means["CYCLES"]["mean"], rel=0.12), engine


@needs_gl
def test_material_preview_shows_the_bake(baked, tmp_path):
    """Material Preview (Eevee in a viewport with a window) shows what the Eevee render shows. The
    viewport renders without overlays: with them its image clips and is coarse in the dark (measured
    on 3.4: means 0.078 against the render's 0.112, medians red 0.0339 against 0.0315, blue 0.0092
    against 0.0067; without, 0.113 and 0.0318, 0.0067). Medians, as the engines' antialiasing of the
    ceiling above the lamp differs. Without the bake the view is black (the lamp is hidden), so these
    bars still tell the two apart."""
    bake = baked("cornell", *blender_run.DRAFT)
    command = [blender_run.XVFB_RUN, "-a", "-s", "-screen 0 1280x720x24", blender_run.BLENDER, "--factory-startup",
               str(bake.output), "--python", str(blender_run.SCRIPTS / "material_preview.py"), "--",
               str(SIZE), str(tmp_path / "preview.exr"), EMITTER]
    process = subprocess.run(command, capture_output=True, text=True, timeout=180,
                             env=dict(os.environ, **blender_run.returning_user_folders(tmp_path / "user")))
    lines = [line for line in process.stdout.splitlines() if line.startswith(blender_run.RESULT_PREFIX)]
    assert len(lines) == 1, blender_run.describe(process)
    preview = json.loads(lines[0][len(blender_run.RESULT_PREFIX):])
    assert preview["shading"] == "MATERIAL"
    rendered = render(bake.output, "EEVEE", tmp_path, "on", EMITTER)
    assert preview["median"] == pytest.approx(rendered["median"], rel=0.1, abs=3e-3)


def test_the_switch_off_renders_like_the_unbaked_file(baked, tmp_path):
    # One shot, no ambient term: the baked light is the lamp's direct light alone, far from what
    # Cycles renders, so the switch visibly changes the render however accurate a full bake is.
    bake = baked("cornell", "--max-shots", "1", "--no-ambient")
    off = render(bake.output, "CYCLES", tmp_path, "off")
    unbaked = render(bake.source, "CYCLES", tmp_path, "on")
    baked_light = render(bake.output, "CYCLES", tmp_path, "on")
    assert off["mean"] == pytest.approx(unbaked["mean"], rel=0.01)
    assert baked_light["mean"] != pytest.approx(unbaked["mean"], rel=0.05), "the switch must change the render"


@pytest.mark.parametrize("engine", ["CYCLES", pytest.param("EEVEE", marks=needs_gl)])
def test_an_object_without_bake_keeps_its_look_in_a_shared_material(shared_material_scene, tmp_path, engine):
    """The left half of the image holds the baked plane, the right half the unbaked one; each
    covers half of its half."""
    scene = shared_material_scene.result
    result = render(shared_material_scene.after, engine, tmp_path, size=32)
    assert result["left"] == pytest.approx([0.5 * v for v in scene["radiance"]["Baked"]], rel=0.03, abs=2e-3)
    assert result["right"] == pytest.approx([0.5 * v for v in scene["glow"]], rel=0.03, abs=2e-3)


def test_objects_without_a_material_or_nodes_get_the_baked_light(shared_material_scene):
    before, after = (blender_run.run_script("bake_state", "state", blend=blend)[0]
                     for blend in (shared_material_scene.before, shared_material_scene.after))
    objects, materials = after["objects"], after["materials"]
    assert objects["NoMaterial"]["slots"] == objects["EmptySlot"]["slots"] == ["Radiosity Surface"]
    assert objects["Unbaked"]["bake_attributes"] == [] and objects["Baked"]["slots"] == ["Glow"]
    for name, outputs in (("Glow", 1), ("Radiosity Surface", 1), ("Plain", 2)):  # Plain: one per engine
        assert materials[name]["use_nodes"] and materials[name]["light_groups"] == outputs, name
    assert materials["Unused"] == before["materials"]["Unused"]
    linked, unused = sorted(shared_material_scene.result["warnings"])
    assert "'Library' is linked from" in linked and "LIBRARY.blend" in linked, linked
    assert "'Unused' does not use nodes" in unused, unused


def test_remove_bake_gives_back_the_file_as_it_was(shared_material_scene):
    before, = blender_run.run_script("bake_state", "state", blend=shared_material_scene.before)
    removed, = blender_run.run_script("bake_state", "remove-all", blend=shared_material_scene.after)
    assert removed == before


def test_remove_bake_from_selected_objects_keeps_the_light_that_others_use(baked):
    bake = baked("cornell", *blender_run.DRAFT)
    before, = blender_run.run_script("bake_state", "state", blend=bake.source)
    baked_state, one_removed, all_removed = blender_run.run_script(
        "bake_state", "state", "remove:ShortBox", "remove-all", blend=bake.output)
    short_box = one_removed["objects"]["ShortBox"]
    assert short_box["bake_attributes"] == [] and short_box["modifiers"] == []
    assert one_removed["objects"]["TallBox"] == baked_state["objects"]["TallBox"]
    assert one_removed["materials"]["White"] == baked_state["materials"]["White"], "White is still baked elsewhere"
    assert all_removed == before


def test_the_material_override_is_an_option_that_remove_bake_takes_off(baked):
    bake = baked("cornell", *blender_run.DRAFT, "--material-override")
    overridden, removed = blender_run.run_script("bake_state", "state", "remove-all", blend=bake.output)
    assert overridden["material_override"] == "Radiosity Emission"
    assert removed["material_override"] is None and "Radiosity Emission" not in removed["material_names"]
    default, = blender_run.run_script("bake_state", "state", blend=baked("cornell", *blender_run.DRAFT).output)
    assert default["material_override"] is None


@pytest.mark.parametrize("options", [(), ("--no-viewing",)], ids=["default", "no-viewing"])
def test_solid_mode_shows_the_bake_in_the_current_screen_only(baked, options):
    bake = baked("cornell", *blender_run.DRAFT, *options)
    before, = blender_run.run_script("bake_state", "state", blend=bake.source)
    after, = blender_run.run_script("bake_state", "state", blend=bake.output)
    assert after["view_transform"] == before["view_transform"]
    solid, expected = after["solid"], before["solid"]
    if not options:
        screen = expected["current_screen"]
        shown = {screen: [["FLAT", "VERTEX"]] * len(expected["screens"][screen])}
        expected = dict(expected, workbench=["FLAT", "VERTEX"], screens=dict(expected["screens"], **shown))
    assert solid == expected


def test_rebaking_does_not_stack_the_light_group(baked):
    bake = baked("cornell", *blender_run.DRAFT)
    first, second = blender_run.run_script("bake_state", "state", "rebake", blend=bake.output)
    assert second["bake_warnings"] == [], "the bake must read the materials through its own light group"
    assert second["materials"] == first["materials"]
    assert second["node_groups"] == first["node_groups"] == ["Radiosity Display", "Radiosity Light"]
    assert all(material["light_groups"] == 1 for material in first["materials"].values())
