"""Where the window rooms' deficit against Cycles comes from: the same room baked at finer faces and
more samples, each against Cycles as the user has it (docs/ACCURACY.md, cases 17 and 21).

/usr/bin/python3 bench/window_refinement.py --out OUT [--fixture sky_room] [--frame 1] \
    [--variants 0.25:1:16,0.25:1:64,0.25:0.25:64,0.125:1:16,0.125:0.25:64] [--cycles-samples 4096] \
    [--label bake]

Each variant ROOM_STEP:GROUND_STEP:SAMPLES is the fixture's generator with its room's faces of
ROOM_STEP and its ground's of GROUND_STEP (bench/make_variant.py), baked by bake.py with SAMPLES
visibility rays (tolerance 1e-5: at 1e-4 the room's own solve was 0.48 % short, as large as the
figures' differences) and by Cycles (tools/cycles_bake.py, materials as authored, two seeds, interior margin
0.1, as tests/blender/test_world.py). Prints, per variant, relative RMS and bias of each object and
the bias of each of the room's surfaces at its interior corners; writes OUT/window_refinement_LABEL.json.
Every step is cached: the variant and Cycles' bakes in OUT/VARIANT/, ours in OUT/VARIANT/LABEL/, so
another build of the library (ANIMRAD_LIBRARY) measured under another label meets the same
references. Blender: $BLENDER or blender.
"""
import argparse
import os
import subprocess
import sys

import numpy as np

import benchlib

sys.path.insert(0, os.path.join(benchlib.REPOSITORY, "tools"))
import cycles_bake  # noqa: E402  (its load() and figures() need numpy only)

BLENDER = os.environ.get("BLENDER", "blender")
OBJECTS = ("Room", "Block", "Ground")
SEEDS = (0, 1)
INTERIOR_MARGIN = 0.1
TOLERANCE = "1e-5"
# The room's surfaces by their normal (its faces point inwards; the window is in the +x wall). Its
# floor has no interior corners: the ground is 1 cm under it.
SURFACES = {"ceiling": (0, 0, -1), "window wall": (-1, 0, 0), "back wall": (1, 0, 0),
            "side walls": None}
# Run in Blender on a baked file: the room's corner normals and each object's baked corner colours.
VALUES_SCRIPT = """
import bpy, numpy as np, sys
sys.path.insert(0, sys.argv[-3])
import cycles_bake
attribute, output = sys.argv[-2], sys.argv[-1]
room = bpy.data.objects["Room"]
arrays = {"normals": np.array([(room.matrix_world.to_3x3() @ polygon.normal).normalized()
                               for polygon in room.data.polygons for _ in polygon.loop_indices])}
for name in %r:
    arrays[name] = cycles_bake.corner_attribute(bpy.data.objects[name], attribute)
np.savez(output, **arrays)
""" % (OBJECTS,)


def blender(*arguments, blend=None):
    """Runs Blender headless; its output is shown only when it fails."""
    command = [BLENDER, "-b"] + ([str(blend)] if blend else ["--factory-startup"]) + \
        ["--python-exit-code", "1"] + [str(a) for a in arguments]
    process = subprocess.run(command, capture_output=True, text=True)
    if process.returncode != 0:
        raise SystemExit("failed: %s\n%s%s" % (" ".join(command), process.stdout[-4000:], process.stderr[-4000:]))


def cycles_run(blend, frame, samples, seed, output):
    """Cycles' bake of the variant's objects (and their interior corners), cached in output."""
    if not os.path.exists(output):
        blender("-P", os.path.join(benchlib.REPOSITORY, "tools", "cycles_bake.py"), "--",
                "--objects", ",".join(OBJECTS), "--frames", "%d:%d" % (frame, frame), "--samples", samples,
                "--seed", seed, "--keep-principled", "--interior-margin", INTERIOR_MARGIN, "--output", output,
                blend=blend)
    return cycles_bake.load(output)


def variant(args, room_step, ground_step, samples):
    folder = os.path.join(args.out, "%s_room%g_ground%g_s%d" % (args.fixture, room_step, ground_step, samples))
    ours_folder = os.path.join(folder, args.label)
    os.makedirs(ours_folder, exist_ok=True)
    source, baked = os.path.join(folder, "scene.blend"), os.path.join(ours_folder, "baked.blend")
    values_path = os.path.join(ours_folder, "values.npz")
    if not os.path.exists(source):
        blender("-P", os.path.join(benchlib.REPOSITORY, "bench", "make_variant.py"), "--", args.fixture,
                "ROOM_STEP=%r" % room_step, "GROUND_STEP=%r" % ground_step, source)
    attribute = "radiosity_%04d" % args.frame
    if not os.path.exists(values_path):
        blender("-P", os.path.join(benchlib.REPOSITORY, "bake.py"), "--", "--output", baked, "--no-viewing",
                "--frames", "%d:%d" % (args.frame, args.frame), "--tolerance", TOLERANCE, "--samples", samples,
                "--storage-bound", "0", blend=source)  # every frame as it is: the attribute read below
        script = os.path.join(ours_folder, "values.py")
        with open(script, "w", encoding="utf-8") as file:
            file.write(VALUES_SCRIPT)
        blender("-P", script, "--", os.path.join(benchlib.REPOSITORY, "tools"), attribute, values_path, blend=baked)
    runs = [cycles_run(source, args.frame, args.cycles_samples, seed, os.path.join(folder, "cycles_%d.npz" % seed))
            for seed in SEEDS]
    extras = runs[0][2]
    result = {"room_step": room_step, "ground_step": ground_step, "samples": samples, "objects": {}, "room": {}}
    with np.load(values_path) as data:
        ours_by_object = {name: data[name] for name in OBJECTS}
        normals = data["normals"]
    for name in OBJECTS:
        interior = extras[(name, "interior")]
        references = [values[name][0][interior] for values, _, _ in runs]
        rms, bias, noise = cycles_bake.figures(ours_by_object[name][interior], references)
        result["objects"][name] = {"corners": int(interior.sum()), "rms": rms, "bias": bias, "noise": noise}
    interior = extras[("Room", "interior")]
    for surface, normal in SURFACES.items():
        if normal is None:
            chosen = np.abs(np.abs(normals[:, 1]) - 1) < 1e-3
        else:
            chosen = np.all(np.abs(normals - np.array(normal)) < 1e-3, axis=1)
        chosen &= interior
        if chosen.any():
            references = [values["Room"][0][chosen] for values, _, _ in runs]
            result["room"][surface] = cycles_bake.figures(ours_by_object["Room"][chosen], references)[1]
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--fixture", default="sky_room", choices=("sky_room", "sun_room"))
    parser.add_argument("--frame", type=int, default=1)
    parser.add_argument("--variants", default="0.25:1:16,0.25:1:64,0.25:0.25:64,0.125:1:16,0.125:0.25:64")
    parser.add_argument("--cycles-samples", type=int, default=4096)
    parser.add_argument("--label", default="bake", help="names our bakes' folder (a build of the library)")
    args = parser.parse_args()
    results = []
    for text in args.variants.split(","):
        room_step, ground_step, samples = text.split(":")
        result = variant(args, float(room_step), float(ground_step), int(samples))
        results.append(result)
        line = ", ".join("%s %+.2f %% (RMS %.2f %%)" % (name, 100 * o["bias"], 100 * o["rms"])
                         for name, o in result["objects"].items())
        room = ", ".join("%s %+.2f %%" % (surface, 100 * bias) for surface, bias in result["room"].items())
        print("room %g m, ground %g m, %d samples: %s; room by surface: %s"
              % (result["room_step"], result["ground_step"], result["samples"], line, room), flush=True)
    benchlib.save_json(args.out, "window_refinement_" + args.label,
                       {"fixture": args.fixture, "frame": args.frame, "cycles_samples": args.cycles_samples,
                        "label": args.label, "variants": results})


main()
