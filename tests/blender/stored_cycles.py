"""Cycles' reference bakes of the committed fixtures, stored in tests/cycles_references/ so that a
test run compares against them without path-tracing them again (they were most of the suite's
time: thousands of samples a corner, two seeds, on both CI lanes).

A stored reference is Cycles' own bake (tools/cycles_bake.py) of blend_fixtures/FIXTURE.blend as
the user has it, never anything the library made. It is used only when its key matches: the key
hashes the fixture's bytes, tools/cycles_bake.py and the add-on module it reads, the bake's
arguments and the Blender release (its Cycles). Anything else (a changed fixture, another
Blender) bakes it again here, as the tests did before, and says so. To store new references run
the tests with ANIMRAD_STORE_CYCLES=1 and commit tests/cycles_references/ (a new one replaces the
older one of the same fixture, arguments, seed and Blender version).
"""

import hashlib
import os
import shutil
import sys

import blender_run

sys.path.insert(0, str(blender_run.REPO / "tools"))
import cycles_bake  # noqa: E402  (load() needs numpy only)

STORE = blender_run.REPO / "tests" / "cycles_references"
TOOL = blender_run.REPO / "tools" / "cycles_bake.py"
TOOL_READS = (TOOL, blender_run.REPO / "addon" / "display_names.py")
SEEDS = (0, 1)
STORE_VARIABLE = "ANIMRAD_STORE_CYCLES"


def _digest(*parts):
    hasher = hashlib.sha256()
    for part in parts:
        data = part if isinstance(part, bytes) else str(part).encode()
        hasher.update(len(data).to_bytes(8, "little"))
        hasher.update(data)
    return hasher.hexdigest()


def _arguments(objects, frames, samples, seed, margin, lambertian):
    return ["--objects", ",".join(objects), "--frames", "%d:%d" % (frames[0], frames[-1]), "--samples", samples,
            "--seed", seed, "--interior-margin", margin, *([] if lambertian else ["--keep-principled"])]


def _inputs(fixture):
    """What a reference of FIXTURE depends on besides its arguments: the fixture's bytes, the tool's
    and the Blender release (read once for both seeds)."""
    return [(blender_run.FIXTURES / f"{fixture}.blend").read_bytes(), *(path.read_bytes() for path in TOOL_READS),
            blender_run.blender_release()]


def _path(fixture, inputs, arguments):
    key = _digest(*inputs, *arguments)
    seed = arguments[arguments.index("--seed") + 1]
    prefix = f"{fixture}-{_digest(*arguments)[:8]}-seed{seed}-blender{blender_run.blender_release()}-"
    return STORE / f"{prefix}{key[:16]}.npz", prefix


def reference(fixture, objects, frames, samples, margin, folder, lambertian=False):
    """Cycles' bake of the objects of blend_fixtures/FIXTURE.blend at each frame, for each seed in
    SEEDS: a list of cycles_bake.load() results (values, frames, extras), extras holding each
    object's interior corners (margin) as (NAME, "interior"). Materials as authored, unless
    lambertian (Principled BSDFs rewired to Diffuse, cycles_bake.py). From the store when stored for
    exactly this input, else baked in folder."""
    runs, inputs = [], _inputs(fixture)
    for seed in SEEDS:
        arguments = _arguments(objects, frames, samples, seed, margin, lambertian)
        stored, prefix = _path(fixture, inputs, arguments)
        if stored.exists():
            print(f"Cycles reference: stored {stored.relative_to(blender_run.REPO)}")
            runs.append(cycles_bake.load(stored))
            continue
        output = folder / f"cycles_{fixture}_{seed}.npz"
        source = blender_run.copy_fixture(fixture, folder / f"cycles_{fixture}_{seed}")
        blender_run.check(blender_run.blender("-P", TOOL, "--", *arguments, "--output", output, blend=source))
        print(f"Cycles reference: baked now ({stored.name} is not stored)")
        if os.environ.get(STORE_VARIABLE) == "1":
            STORE.mkdir(exist_ok=True)
            for older in STORE.glob(f"{prefix}*.npz"):
                older.unlink()
            shutil.copy(output, stored)
            print(f"Cycles reference: stored as {stored.relative_to(blender_run.REPO)}")
        runs.append(cycles_bake.load(output))
    return runs
