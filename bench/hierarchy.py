"""Hierarchical shooting against single-face shooting, both against the fine answer (issue: converged
bakes in seconds). Equal tolerance and equal time, on one exported scene:

/usr/bin/python3 bench/hierarchy.py --build B --out OUT --name cornell --scene cornell.animrad \
    [--tolerances 0.1,0.03,0.01,0.003,0.001,0.0001] [--threads 1] [--reference FILE] \
    [--methods faces,flat,hierarchy,traced]

1. The fine answer: single faces (--patch-faces 1), 64 samples, tolerance 1e-5 and another sample
   pattern (--seed 99), cached in OUT/ref/ under a digest of the scene and the options (or
   --reference, a results file made that way). It is made by none of the methods measured: their
   16 points a face of seed 0 would share their Cranley-Patterson shift and radical-inverse
   coordinates with a 64-point set of seed 0.
2. For each tolerance, single faces (--patch-faces 1), coplanar patches alone (--flat-patches: a
   face of a curved surface shoots alone), the library's default (patches of up to 64 coplanar
   faces or curved clusters, with their faces' own radiance, each patch's later shots taken from
   its kept links) and the same with every shot traced (--no-links: the same results; each of
   --methods, all by default), all with the ambient term
   as the add-on's presets bake: shots, rays, solve time, links kept and the largest relative RMS
   error over frames against the fine answer. Runs alternate between the methods, so all see the
   same machine load.
Writes OUT/hierarchy_NAME.json and OUT/hierarchy_NAME.png (error against time).
"""
import os
import time

import benchlib

METHODS = {"faces": ("single faces", {"patch_faces": 1}),
           "flat": ("coplanar patches alone", {"patch_faces": 0, "flat_patches": True}),
           "hierarchy": ("patches and curved clusters (default)", {"patch_faces": 0}),
           "traced": ("default, every shot traced", {"patch_faces": 0, "links": False})}


def fine_reference(args):
    if args.reference:
        return args.reference
    options = {"patch_faces": 1, "samples": 64, "tolerance": 1e-5, "threads": 0, "seed": 99}
    folder = os.path.join(args.out, "ref")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "%s_%s.bin" % (args.name, benchlib.file_digest(args.scene, sorted(options.items()))))
    if not os.path.exists(path):
        started = time.perf_counter()
        benchlib.run_animrad(args.build, args.scene, path + ".tmp", **options)
        os.replace(path + ".tmp", path)
        print("reference: %.0f s" % (time.perf_counter() - started))
    return path


def error_of(scene, masks, reference, results_path):
    values = benchlib.stack(benchlib.read_results(results_path), masks)
    return float(benchlib.relative_rms_per_frame(values, reference).max())


def main():
    parser = benchlib.scene_run_parser(__doc__.splitlines()[0])
    parser.add_argument("--tolerances", default="0.1,0.03,0.01,0.003,0.001,0.0001")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--reference")
    parser.add_argument("--methods", default=",".join(METHODS))
    args = parser.parse_args()
    methods = args.methods.split(",")
    os.makedirs(args.out, exist_ok=True)
    scene = benchlib.read_scene(args.scene)
    masks = benchlib.corner_masks(scene)
    reference = benchlib.stack(benchlib.read_results(fine_reference(args)), masks)
    runs = {key: [] for key in methods}
    results_path = os.path.join(args.out, "hierarchy_run.bin")
    for tolerance in [float(t) for t in args.tolerances.split(",")]:
        for key in methods:
            stats = benchlib.run_animrad(args.build, args.scene, results_path, tolerance=tolerance, ambient=True,
                                         threads=args.threads, **METHODS[key][1])
            run = {"tolerance": tolerance, "shots": stats["shots"], "rays": stats["rays"],
                   "seconds": stats["seconds_total"], "link_mb": stats["link_bytes"] / 1e6,
                   "peak_mib": stats["peak_mib"], "error": error_of(scene, masks, reference, results_path)}
            runs[key].append(run)
            print("%-10s tolerance %-7g %6d shots %11d rays %8.2f s  links %7.1f MB  error %6.3f %%" %
                  (key, tolerance, run["shots"], run["rays"], run["seconds"], run["link_mb"], 100 * run["error"]))
    os.remove(results_path)
    benchlib.save_json(args.out, "hierarchy_" + args.name, {"scene": args.scene, "threads": args.threads,
                                                           "runs": runs})
    plot(args, runs)


def plot(args, runs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(figsize=(6, 4))
    for key in runs:
        axes.loglog([r["seconds"] for r in runs[key]], [100 * r["error"] for r in runs[key]], "o-",
                    label=METHODS[key][0])
    axes.set_xlabel("solve time (s, %d thread%s)" % (args.threads, "" if args.threads == 1 else "s"))
    axes.set_ylabel("largest RMS error over frames (% of level)")
    axes.set_title("%s: error against the fine answer" % args.name)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(os.path.join(args.out, "hierarchy_%s.png" % args.name), dpi=100)


if __name__ == "__main__":
    main()
