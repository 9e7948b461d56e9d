"""addon/compact_storage.py: the elements corners share, and the compact storage over time held to
its bound on every frame, measured here against the values themselves in double. Runs without
Blender: the module is pure data (numpy)."""

import importlib.util
import shutil
import subprocess

import numpy as np
import pytest

import blender_run

_spec = importlib.util.spec_from_file_location("animrad_compact_storage",
                                               blender_run.REPO / "addon" / "compact_storage.py")
compact_storage = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compact_storage)


def frame_errors(values, weight, compact):
    """Each frame's RMS error over corners of what the display shows, relative to the RMS level of
    all corners over all frames (values (F, N, 3), weight (N,) the corners of each element)."""
    values = values.astype(np.float64)
    level = np.sqrt(np.einsum("fnc,fnc,n->", values, values, weight) / (3 * weight.sum() * len(values)))
    errors = []
    for f in range(len(values)):
        difference = compact_storage.reconstruct(compact, f).astype(np.float64) - values[f]
        errors.append(np.sqrt(np.einsum("nc,nc,n->", difference, difference, weight) / (3 * weight.sum())) / level)
    return np.array(errors)


def lights_mixed(frames, elements, lights, seed):
    """A static room under `lights` lights whose strengths change every frame: radiosity is linear in
    the emitters, so every frame is a mix of `lights` images."""
    rng = np.random.default_rng(seed)
    images = rng.uniform(0.0, 2.0, (lights, elements, 3))
    strengths = rng.uniform(0.0, 1.0, (frames, lights))
    return np.einsum("fl,lnc->fnc", strengths, images).astype(np.float32)


def test_elements_share_vertices_only_where_their_corners_agree_in_every_layer_and_frame():
    # Corners 0-2 on vertex 0 agree everywhere; vertex 1's corners 3 and 4 differ in layer 1,
    # frame 1 only; corner 5 has no vertex; vertex 2's corners 6 and 7 agree.
    corner_vertex = np.array([0, 0, 0, 1, 1, -1, 2, 2])
    values = np.ones((2, 3, 8, 3), dtype=np.float32)
    values[..., :3, :] = 0.25
    values[1, 1, 4, 2] = 0.5
    values[:, :, 6:, :] = 3.0
    elements = compact_storage.elements(list(values), corner_vertex)
    of = elements.of_corner
    assert of[0] == of[1] == of[2] and of[6] == of[7]
    assert len({of[0], of[3], of[4], of[5], of[6]}) == 5
    assert len(elements.corners) == 5 and elements.corners.sum() == 8
    assert sorted(elements.corners.tolist()) == [1, 1, 1, 2, 3]
    assert np.all(of[elements.first_corner] == np.arange(5))
    # Each element's value is that of every corner it holds.
    assert np.array_equal(values[:, :, elements.first_corner, :][:, :, of, :], values)


def test_lights_that_change_colour_are_a_few_images_and_nothing_per_frame():
    values = lights_mixed(frames=60, elements=500, lights=3, seed=1)
    weight = np.ones(500)
    compact = compact_storage.compress(values, weight, bound=0.002)
    assert compact.images.shape == (3, 500, 3) and compact.weights.shape == (60, 3)
    assert len(compact.kept) == 0
    errors = frame_errors(values, weight, compact)
    assert errors.max() < 1e-5  # exact but for float32 rounding
    assert np.allclose(errors, compact.errors, rtol=1e-3, atol=1e-9)
    assert compact.stored_values() == 3 * 500 + 60 * 3


def test_a_moving_shadow_keeps_only_the_elements_it_crosses_per_frame():
    frames, count = 50, 2000
    values = lights_mixed(frames, count, lights=2, seed=2)
    for f in range(frames):  # a shadow sweeping over elements 100..299, ten at a time
        values[f, 100 + 4 * f:110 + 4 * f] *= 0.1
    weight = np.random.default_rng(3).integers(1, 5, count).astype(np.float64)
    for bound in (0.002, 0.01):
        compact = compact_storage.compress(values, weight, bound)
        errors = frame_errors(values, weight, compact)
        assert errors.max() <= bound
        assert np.all(compact.errors <= bound)
        # The two lights' images, and per frame only the elements the shadow crosses.
        assert compact.images.shape[0] == 2
        assert 0 < len(compact.kept) <= 206 and set(compact.kept.tolist()) <= set(range(100, 306))
        assert compact.stored_values() <= 2 * count + 2 * frames + 206 * frames
    # A looser bound never stores more.
    assert (compact_storage.compress(values, weight, 0.01).stored_values()
            <= compact_storage.compress(values, weight, 0.002).stored_values())


def test_noise_stays_within_the_bound_and_never_stores_more_than_every_frame():
    rng = np.random.default_rng(4)
    values = rng.uniform(0.0, 1.0, (30, 400, 3)).astype(np.float32)
    weight = np.ones(400)
    compact = compact_storage.compress(values, weight, bound=0.002)
    assert frame_errors(values, weight, compact).max() <= 0.002
    assert compact.stored_values() <= 30 * 400
    # With one image allowed the basis cannot help: every element is kept, exactly.
    single = compact_storage.compress(values, weight, bound=0.002, max_images=1)
    assert frame_errors(values, weight, single).max() == 0.0


def test_darkness_stores_nothing_and_shows_black():
    values = np.zeros((10, 50, 3), dtype=np.float32)
    compact = compact_storage.compress(values, np.ones(50), bound=0.002)
    assert compact.stored_values() == 0
    assert not compact_storage.reconstruct(compact, 3).any()


def test_the_same_light_is_stored_bitwise_the_same():
    values = lights_mixed(frames=40, elements=300, lights=4, seed=5)
    values[:, :20] += np.random.default_rng(6).uniform(0, 0.5, (40, 20, 3)).astype(np.float32)
    weight = np.ones(300)
    first, second = (compact_storage.compress(values, weight, 0.002) for _ in range(2))
    for a, b in zip(first, second):
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("frames", [1, 2])
def test_one_or_two_frames(frames):
    values = lights_mixed(frames, 100, lights=3, seed=7)
    compact = compact_storage.compress(values, np.ones(100), 0.002)
    assert frame_errors(values, np.ones(100), compact).max() <= 0.002
    assert compact.stored_values() <= frames * 100


# --- The bake in compact storage, in Blender ------------------------------------------------------
# One solve per fixture (exported, solved by the CLI), imported twice: every frame as it is, and in
# compact storage. What the display shows is read without the add-on, as playback and renders do.

BOUND = 0.002
ELEMENTS, FRAMES = " Radiosity Elements", " Radiosity Frames"  # compact storage's carriers of an object
# Where a bake is held: the mesh; a carrier of the evaluated surface (modifiers); a carrier beside a
# mesh linked from a library (linked, its library copied beside it); instances that only block.
FIXTURES = ("moving_emitter", "textured", "modifiers", "linked", "instances")


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    made = {}

    def make(name):
        if name not in made:
            folder = tmp_path_factory.mktemp("compact_" + name)
            source = blender_run.copy_fixture(name, folder)
            if name == "linked":
                shutil.copy(blender_run.FIXTURES / "linked_library.blend", folder / "linked_library.blend")
            scene, results = folder / "scene.animrad", folder / "results.bin"
            blender_run.check(blender_run.bake(source, "--export-scene", scene, "--export-only"))
            blender_run.check(subprocess.run(
                [str(blender_run.build_folder() / "animrad"), str(scene), "--tolerance", "0.05", "--ambient",
                 "--quiet", "--results", str(results)], capture_output=True, text=True,
                timeout=blender_run.TIMEOUT_SECONDS))
            files = {}
            for kind, options in (("per_frame", ()), ("compact", ("--storage-bound", str(BOUND)))):
                files[kind] = folder / (kind + ".blend")
                blender_run.check(blender_run.bake(source, "--import-results", results, "--output", files[kind],
                                                   *options))
            shown, carriers = {}, {}
            for kind, path in files.items():
                listing = blender_run.run_script("display_values", folder / (kind + ".npz"), blend=path)
                assert not listing["addon_loaded"]
                shown[kind] = dict(np.load(folder / (kind + ".npz")))
                carriers[kind] = listing["carriers"]
            made[name] = {"files": files, "shown": shown, "carriers": carriers, "frames": listing["frames"]}
        return made[name]
    return make


@pytest.mark.parametrize("fixture", FIXTURES)
def test_compact_storage_shows_every_frame_within_its_bound(stored, fixture):
    made = stored(fixture)
    exact, compact = made["shown"]["per_frame"], made["shown"]["compact"]
    assert sorted(exact) == sorted(compact) and exact
    layers = {key.rsplit("|", 1)[0] for key in exact}
    worst = 0.0
    for layer in layers:
        keys = [key for key in exact if key.rsplit("|", 1)[0] == layer]
        level = np.sqrt(np.mean([np.mean(exact[key].astype(np.float64) ** 2) for key in keys]))
        for key in keys:
            error = np.sqrt(np.mean((compact[key].astype(np.float64) - exact[key]) ** 2))
            assert error <= BOUND * level * 1.001 + 1e-9, (key, error / level)
            worst = max(worst, error / level if level > 0 else 0.0)
    sizes = [made["files"][kind].stat().st_size for kind in ("per_frame", "compact")]
    print("%s: %d layers, %d frames, largest error %.3g of the level; %d -> %d bytes"
          % (fixture, len(layers), len(made["frames"]), worst, *sizes))


def compact_objects(made):
    """The objects a compact import stored compactly: those with an elements' carrier."""
    return {name[:-len(ELEMENTS)] for name in made["carriers"]["compact"] if name.endswith(ELEMENTS)}


@pytest.mark.parametrize("fixture", FIXTURES)
def test_compact_storage_is_two_carriers_an_object_where_it_stores_less(stored, fixture):
    made = stored(fixture)
    objects = compact_objects(made)
    expected = {name + suffix for name in objects for suffix in (ELEMENTS, FRAMES)}
    # Beside the carriers of evaluated surfaces (modifiers), which hold each corner's element instead.
    assert set(made["carriers"]["compact"]) == expected | set(made["carriers"]["per_frame"])
    sizes = [made["files"][kind].stat().st_size for kind in ("per_frame", "compact")]
    if len(made["frames"]) == 1:  # a still: every frame as it is stores less, and exactly
        assert not objects and sizes[1] <= sizes[0] * 1.01, sizes
    if len(made["frames"]) > 2:
        assert objects and sizes[1] < sizes[0], sizes


def test_a_compact_bake_is_replaced_and_removed_whole(stored, tmp_path):
    made = stored("moving_emitter")
    baked = tmp_path / "compact.blend"
    shutil.copy(made["files"]["compact"], baked)
    report = blender_run.run_script("compact_rebake_and_remove", blend=baked)
    compact_carriers = sorted(name + suffix for name in compact_objects(made) for suffix in (ELEMENTS, FRAMES))
    assert compact_carriers and report["before"]["carriers"] == compact_carriers
    assert report["after_per_frame"]["carriers"] == [] and report["after_per_frame"]["elements"] == []
    assert report["after_per_frame"]["per_frame"]
    assert report["after_compact"]["carriers"] == compact_carriers
    # The frames' carriers hold one attribute a layer; the objects compact storage would not halve
    # keep every frame as it is.
    assert report["after_compact"]["elements"]
    assert set(report["after_compact"]["per_frame"]).isdisjoint(report["after_compact"]["elements"])
    assert report["remove"] == ["FINISHED"]
    assert report["after_remove"] == {"carriers": [], "carrier_meshes": [], "per_frame": [], "elements": []}


@pytest.mark.parametrize("value", ["0.5", "-0.001", "nan"])
def test_a_storage_bound_out_of_range_is_a_usage_error(tmp_path, value):
    source = blender_run.copy_fixture("moving_emitter", tmp_path)
    process = blender_run.bake(source, "--storage-bound", value, "--output", tmp_path / "out.blend")
    assert process.returncode == 2, blender_run.describe(process)
    blender_run.check_refused(process, "--storage-bound", "must lie in [0, 0.1]")
    assert not (tmp_path / "out.blend").exists()


def test_an_object_past_the_displays_exact_index_is_stored_per_frame_and_named(tmp_path):
    # The limit lowered to one value stands for an animation whose frames' runs pass 2^24 points.
    source = blender_run.copy_fixture("moving_emitter", tmp_path)
    result = blender_run.run_script("compact_index_limit", "1", blend=source)
    assert result["baked"] and result["elements"] == []
    assert set(result["per_frame"]) >= set(result["baked"])
    # Named: the objects that compact storage would have stored (not those it would not halve).
    warned = {warning.split("'")[1] for warning in result["warnings"]
              if "compact storage would need" in warning and "stored every frame as it is" in warning}
    assert warned and warned <= set(result["baked"]), result["warnings"]


def test_bake_py_stores_compact_by_default_and_every_frame_with_a_bound_of_zero(tmp_path, summary_of):
    # moving_emitter: 10 frames, so compact storage stores less for most of its objects
    source = blender_run.copy_fixture("moving_emitter", tmp_path)
    for name, options in (("default", ()), ("zero", ("--storage-bound", "0"))):
        output = tmp_path / (name + ".blend")
        # blender_run.blender, not blender_run.bake: that one stores every frame unless told
        blender_run.check(blender_run.blender("-P", blender_run.BAKE_SCRIPT, "--", "--output", output,
                                              *blender_run.DRAFT, *options, blend=source))
        compact = []
        for obj, mesh in summary_of(output)["objects"].items():
            frame_attributes = [a for a in mesh["attributes"] if a[len("radiosity_"):].isdigit()]
            if "radiosity_element" in mesh["attributes"]:
                compact.append(obj)
                assert not frame_attributes, obj
            else:  # every frame as it is, where compact storage would not store less
                assert frame_attributes, obj
        assert bool(compact) == (name == "default"), compact


def test_a_render_of_compact_storage_without_the_addon_shows_each_frames_light(baked, summary_of, tmp_path):
    """test_display's command-line render (Cycles, the floor of animated_material through its own
    material and the bake's light group), of the same bake stored compactly and every frame as it
    is: the two images' means agree within the bound in every frame, and follow the floor's light."""
    exact = baked("animated_material", *blender_run.DRAFT)
    compact = baked("animated_material", *blender_run.DRAFT, "--storage-bound", str(BOUND))
    assert "radiosity_element" in summary_of(compact.output)["objects"]["Floor"]["attributes"]
    frames = (1, 10)
    means = {}
    for kind, bake in (("exact", exact), ("compact", compact)):
        view = tmp_path / (kind + "_view.blend")
        setup = blender_run.run_script("attribute_render_setup", "as-baked", "Floor", "radiosity", "2.0", "4.0",
                                       view, blend=bake.output)
        assert setup["addon_loaded"] is False
        blender_run.check(blender_run.blender("-o", tmp_path / (kind + "_####"), "-f", ",".join(map(str, frames)),
                                              blend=view))
        images = [tmp_path / f"{kind}_{frame:04d}.exr" for frame in frames]
        shown = blender_run.run_script("image_mean", *images)
        means[kind] = [np.array(shown[image.name][:3]) for image in images]
    floor = summary_of(exact.output)["objects"]["Floor"]["radiosity"]
    for frame, exact_mean, compact_mean in zip(frames, means["exact"], means["compact"]):
        assert np.abs(compact_mean - exact_mean).max() <= BOUND * exact_mean.max(), frame
        assert compact_mean == pytest.approx(floor[f"radiosity_{frame:04d}"]["mean"], rel=0.03), frame
    assert means["compact"][1][1] < 0.5 * means["compact"][0][1], "the floor must turn red"
