"""A solve done elsewhere, as on a cluster (README, "Solving on other machines"): bake.py
--export-scene writes the scene file, the animrad CLI solves it (shared by two MPI processes where
MPI is installed), and bake.py --import-results writes its results into the .blend. The imported
file holds bitwise the attributes a bake in Blender with the same options writes, the textured
room's incoming light among them; results of another scene or frame range are refused, and so are
solver options beside --import-results."""

import os
import shutil
import subprocess

import pytest

import blender_run

OPTIONS = ("--tolerance", "0.05", "--samples", "8")  # the add-on adds the ambient term by default


def solve(scene, results):
    """animrad on the scene file: through mpirun on two processes where the MPI build exists."""
    mpi = blender_run.build_folder() / "animrad_cli_mpi"
    command = [str(blender_run.build_folder() / "animrad"), str(scene), *OPTIONS, "--ambient", "--quiet",
               "--results", str(results)]
    environment = dict(os.environ)
    if mpi.exists() and shutil.which("mpirun"):
        command = ["mpirun", "--oversubscribe", "-np", "2", str(mpi), *command[1:]]
        environment.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    else:
        print("MPI build not found: solving with one process")
    process = subprocess.run(command, capture_output=True, text=True, timeout=blender_run.TIMEOUT_SECONDS,
                             env=environment)
    assert process.returncode == 0, f"{command}\n{process.stdout}\n{process.stderr[-4000:]}"


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("import")
    source = blender_run.copy_fixture("textured", folder / "source")
    scene, results = folder / "textured.animrad", folder / "results.bin"
    blender_run.check(blender_run.bake(source, *OPTIONS, "--export-scene", scene, "--export-only"))
    solve(scene, results)
    into = folder / "imported.blend"
    process = blender_run.check(blender_run.bake(source, "--import-results", results, "--output", into))
    assert "imported 1 frames" in process.stdout, blender_run.describe(process)
    baked = folder / "baked.blend"
    blender_run.check(blender_run.bake(source, *OPTIONS, "--output", baked))
    return {"folder": folder, "source": source, "results": results, "imported": into, "baked": baked}


def test_imported_results_equal_a_bake_in_blender(imported):
    ours = blender_run.run_script("radiosity_digest", blend=imported["imported"])["digests"]
    theirs = blender_run.run_script("radiosity_digest", blend=imported["baked"])["digests"]
    assert ours == theirs
    names = {name for attributes in ours.values() for name in attributes}
    assert "radiosity_0001" in names and "radiosity_light_0001" in names, sorted(names)


def test_results_of_another_scene_are_refused(imported):
    other = blender_run.copy_fixture("cornell", imported["folder"] / "other")
    process = blender_run.bake(other, "--import-results", imported["results"], "--output",
                               imported["folder"] / "wrong.blend")
    blender_run.check_refused(process, "results.bin holds results for", "this scene exports")
    assert not (imported["folder"] / "wrong.blend").exists()


@pytest.mark.parametrize("option", [["--tolerance", "0.1"], ["--ambient"], ["--export-scene", "x.animrad"]])
def test_solver_options_beside_an_import_are_usage_errors(imported, option):
    process = blender_run.bake(imported["source"], "--import-results", imported["results"], *option)
    assert process.returncode == 2, blender_run.describe(process)
    blender_run.check_refused(process, "--import-results", option[0])
