"""Error of Cycles bakes and of the solver's runs against a high-sample Cycles reference (measure 1b),
and the Cycles bakes against the converged solution and in flicker (measures 1a and 2).

/usr/bin/python3 bench/cycles_compare.py --out OUT --name door --scene door.animrad [--frame-start 1]

Reads OUT/cycles/NAME_*.json (cycles_runs.py; the bake with the most samples is the reference), the
interior-corner mask OUT/cycles/NAME_interior_*.npz and OUT/error_time_NAME.json (its converged
reference and the runs' kept frames). Errors against Cycles are relative RMS over the interior
non-emitting corners (against the converged solution: every non-emitting corner, as in
error_time.py) of the reference's frames, averaged over those frames.
Writes OUT/cycles_NAME.json.
"""
import argparse
import glob
import json
import os

import sys

import numpy as np

import benchlib

sys.path.insert(0, os.path.join(benchlib.REPOSITORY, "tools"))
import cycles_bake  # noqa: E402  (its load() needs numpy only)


def corner_stack(scene, masks, by_name, frames):
    """The selected corners of Cycles' per-object arrays in mesh order, for frames (indices into the bake)."""
    return benchlib.stack([by_name[m["name"]] for m in scene["meshes"]], masks, frames)


def mean_error(values, reference):
    return float(benchlib.relative_rms_per_frame(values, reference).mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--scene", required=True)
    parser.add_argument("--frame-start", type=int, default=1)
    args = parser.parse_args()
    scene = benchlib.read_scene(args.scene)
    all_masks, static_masks = benchlib.corner_masks(scene), benchlib.corner_masks(scene, static_only=True)
    _, _, interior = cycles_bake.load(glob.glob(os.path.join(args.out, "cycles", args.name + "_interior_*.npz"))[0])
    masks = [m & interior[(mesh["name"], "interior")] for m, mesh in zip(all_masks, scene["meshes"])]
    bakes = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(args.out, "cycles", args.name + "_s*.json")))]
    if not bakes:
        raise SystemExit("no Cycles bakes of %s in %s" % (args.name, args.out))
    reference_bake = max(bakes, key=lambda b: b["samples"])
    ref_values, _, _ = cycles_bake.load(reference_bake["npz"])
    ref_frames = [f - args.frame_start for f in reference_bake["frames"]]
    cycles_ref = corner_stack(scene, masks, ref_values, None)
    error_time = benchlib.load_json(args.out, "error_time_" + args.name)
    converged = benchlib.read_results(error_time["reference"]["results"])
    converged_all = benchlib.stack(converged, all_masks)
    converged_interior = benchlib.stack(converged, masks)
    converged_static = benchlib.stack(converged, static_masks)

    curves = []
    for bake in sorted(bakes, key=lambda b: (b["samples"], b["seed"])):
        if bake is reference_bake:
            continue
        values, _, _ = cycles_bake.load(bake["npz"])
        frames = [f - args.frame_start for f in bake["frames"]]
        shared = [i for i, f in enumerate(frames) if f in ref_frames]
        point = {"samples": bake["samples"], "frames": bake["frames"], "seconds_per_frame": bake["seconds_per_frame"],
                 "error_vs_cycles": mean_error(corner_stack(scene, masks, values, shared),
                                               cycles_ref[[ref_frames.index(frames[i]) for i in shared]])
                 if shared else None,
                 "error_vs_converged": mean_error(corner_stack(scene, all_masks, values, None), converged_all[frames])}
        if len(frames) > 1 and frames == list(range(frames[0], frames[0] + len(frames))):
            point["flicker"] = benchlib.flicker(corner_stack(scene, static_masks, values, None),
                                                converged_static[frames])
        curves.append(point)

    runs = {}
    for method, curve in error_time["curves"].items():
        points = []
        for p in curve["points"]:
            if "kept" not in p:
                continue
            with np.load(p["kept"]) as kept:
                kept_frames = [int(f) for f in kept["frames"]]
                results = [kept[str(m)] for m in range(len(scene["meshes"]))]
            shared = [i for i, f in enumerate(kept_frames) if f in ref_frames]
            if not shared:
                continue
            values = benchlib.stack(results, masks, shared)
            points.append({"budget": p["budget"], "seconds": p["seconds"], "error_vs_cycles": mean_error(
                values, cycles_ref[[ref_frames.index(kept_frames[i]) for i in shared]])})
        runs[method] = points
    converged_vs_cycles = mean_error(converged_interior[ref_frames], cycles_ref)
    benchlib.save_json(args.out, "cycles_" + args.name, {
        "reference": {k: reference_bake[k] for k in ("samples", "frames", "seed", "seconds", "seconds_per_frame")},
        "frames_total": scene["frames"], "interior_corners": int(cycles_ref.shape[1]),
        "corners": int(converged_all.shape[1]), "converged_vs_cycles": converged_vs_cycles,
        "cycles": curves, "runs": runs})
    print("%s: converged solution against Cycles %d samples: %.4f" % (args.name, reference_bake["samples"],
                                                                     converged_vs_cycles))


main()
