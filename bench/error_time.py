"""Error and flicker against time for the solver's methods on one exported scene (measures 1 and 2).

/usr/bin/python3 bench/error_time.py --build B --out OUT --name door --scene door.animrad \
    --patch-faces 64 [--reference tolerance=1e-6] --budgets 25,50,100 --per-frame-budgets 2,4 \
    [--keep-frames 19,20] [--repeats 3]

1. The converged reference: one solve with --reference's options and --patch-faces, cached in
   OUT/ref/ under a digest of the scene file and the options (delete the folder to recompute).
2. For every method (simultaneous PR, with the ambient term, with ambient term and overshooting;
   per-frame PR), all with --patch-faces, and every shot budget: a solve whose results are compared
   with the reference: relative RMS error per frame over non-emitting corners, and the flicker on
   static non-emitting corners (benchlib.flicker). Time is the solve's own time (BVH build and
   shots; not the scene file's reading); the run with the median time of --repeats is kept.
3. The results of frames --keep-frames of every run are kept (OUT/runs/NAME_*.npz) for the
   comparison with Cycles (cycles_compare.py).
Writes OUT/error_time_NAME.json.
"""
import os
import time

import numpy as np

import benchlib

# Method key -> (label, solver options). Every method and the reference use the same --patch-faces:
# patches change the discrete solution itself (on the Cornell room the converged solutions with 64
# and 256 faces a patch differ by 12 % RMS), so each is measured against its own converged solution.
METHODS = {
    "sim": ("simultaneous PR", {}),
    "sim_ambient": ("simultaneous PR + ambient", {"ambient": True}),
    "sim_ambient_overshoot": ("simultaneous PR + ambient + overshoot", {"ambient": True, "overshoot": True}),
    "perframe": ("per-frame PR", {"mode": "per-frame"}),
}


def parse_options(text):
    options = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        options[key] = float(value) if key == "tolerance" else int(value)
    return options


def reference(args):
    options = dict(parse_options(args.reference), patch_faces=args.patch_faces)
    folder = os.path.join(args.out, "ref")
    os.makedirs(folder, exist_ok=True)
    key = benchlib.file_digest(args.scene, sorted(options.items()))
    results_path = os.path.join(folder, "%s_%s.bin" % (args.name, key))
    info = benchlib.load_json(folder, "%s_%s" % (args.name, key))
    if info is None or not os.path.exists(results_path):
        started = time.perf_counter()
        stats = benchlib.run_animrad(args.build, args.scene, results_path + ".tmp", **options)
        os.replace(results_path + ".tmp", results_path)
        info = {"options": options, "seconds_wall": time.perf_counter() - started,
                "shots": stats["shots"], "residual": stats["residual"], "seconds_total": stats["seconds_total"],
                "peak_mib": stats["peak_mib"]}
        benchlib.save_json(folder, "%s_%s" % (args.name, key), info)
        info["cached"] = False
    else:
        info["cached"] = True
    info["results"] = results_path
    return info, benchlib.read_results(results_path)


def main():
    parser = benchlib.scene_run_parser(__doc__.splitlines()[0])
    parser.add_argument("--reference", default="tolerance=1e-6", help="options of the converged solve")
    parser.add_argument("--patch-faces", type=int, default=64)
    parser.add_argument("--budgets", required=True, help="shots of the simultaneous methods")
    parser.add_argument("--per-frame-budgets", default="", help="shots per frame of the per-frame methods")
    parser.add_argument("--methods", default=",".join(METHODS), help="comma-separated subset of: " + ",".join(METHODS))
    parser.add_argument("--keep-frames", default="", help="frames (0-based) whose results are kept for Cycles")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()

    scene = benchlib.read_scene(args.scene)
    error_masks, flicker_masks = benchlib.corner_masks(scene), benchlib.corner_masks(scene, static_only=True)
    ref_info, ref_results = reference(args)
    ref_values, ref_static = benchlib.stack(ref_results, error_masks), benchlib.stack(ref_results, flicker_masks)
    keep = [int(f) for f in args.keep_frames.split(",") if f]
    runs_folder = os.path.join(args.out, "runs")
    os.makedirs(runs_folder, exist_ok=True)
    reference_flicker = float(np.sqrt((np.diff(ref_static, axis=0) ** 2).mean()) / ref_static.mean()) \
        if ref_static.shape[0] > 1 else float("nan")
    curves = {}

    def save():
        benchlib.save_json(args.out, "error_time_" + args.name, {
            "scene": args.scene, "frames": scene["frames"], "corners_measured": int(ref_values.shape[1]),
            "static_corners_measured": int(ref_static.shape[1]), "reference": ref_info,
            "reference_frame_change": reference_flicker, "patch_faces": args.patch_faces, "curves": curves})

    for method in filter(None, args.methods.split(",")):
        label, method_options = METHODS[method]
        options = dict(method_options, patch_faces=args.patch_faces)
        per_frame = options.get("mode") == "per-frame"
        budgets = [int(b) for b in (args.per_frame_budgets if per_frame else args.budgets).split(",") if b]
        points = []
        for budget in budgets:
            results_path = os.path.join(runs_folder, "%s_current.bin" % args.name)
            stats = benchlib.median_run(args.repeats, lambda: benchlib.run_animrad(
                args.build, args.scene, results_path, max_shots=budget, **options))
            results = benchlib.read_results(results_path)
            errors = benchlib.relative_rms_per_frame(benchlib.stack(results, error_masks), ref_values)
            point = {"budget": budget, "shots": stats["shots"], "seconds": stats["seconds_total"],
                     "seconds_all": stats["seconds_shots_all"], "rays": stats["rays"], "residual": stats["residual"],
                     "error_max": float(errors.max()), "error_mean": float(errors.mean()),
                     "errors": errors.tolist(),
                     "flicker": benchlib.flicker(benchlib.stack(results, flicker_masks), ref_static)}
            if keep:
                kept = os.path.join(runs_folder, "%s_%s_%d.npz" % (args.name, method, budget))
                np.savez(kept, frames=np.array(keep), **{str(m): r[keep] for m, r in enumerate(results)})
                point["kept"] = kept
            os.remove(results_path)
            points.append(point)
            print("%s %s %d: %.2f s, error max %.4f, flicker %.4g" % (args.name, method, budget, point["seconds"],
                                                                      point["error_max"], point["flicker"]), flush=True)
        curves[method] = {"label": label, "options": options, "points": points}
        save()  # after every method, so a long run interrupted keeps what it measured


main()
