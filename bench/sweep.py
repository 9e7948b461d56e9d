"""The same shot budget on a series of scene files: time, rays and peak memory per scene (measures 3
and 5: extra frames, faces, frames for memory).

/usr/bin/python3 bench/sweep.py --build B --out OUT --name extra_frames \
    --scenes 1=door_f1.animrad,10=door_f10.animrad --shots 200 [--patch-faces 1] [--repeats 3]

For every scene: --repeats solves by the animrad CLI (the run with the median shot-loop time is
kept), peak resident memory of the process (/usr/bin/time -v), and the memory of the library's
Embree scenes (bench_ceiling --memory-only: the resident-memory growth of building them) with the
library's own estimate of the solve's memory (animrad_scene_estimate_memory). Writes
OUT/NAME.json with one row per scene, keyed by the label before '='.
"""
import json
import os
import subprocess

import benchlib


def memory(build, scene_path, patch_faces):
    output = subprocess.run([os.path.join(build, "bench_ceiling"), scene_path, "--memory-only", "1",
                             "--patch-faces", str(patch_faces), "--threads", str(benchlib.THREADS)],
                            check=True, capture_output=True, text=True).stdout
    return json.loads(output)


def main():
    args, scenes = benchlib.scene_series_arguments(__doc__.splitlines()[0], named=True)
    rows = []
    for label, path in scenes:
        stats = benchlib.median_run(args.repeats, lambda: benchlib.run_animrad(
            args.build, path, max_shots=args.shots, patch_faces=args.patch_faces))
        scene = benchlib.read_scene(path)
        sizes = memory(args.build, path, args.patch_faces)
        row = {"label": label, "scene": path, "frames": scene["frames"],
               "triangles": sum(m["triangles"] for m in scene["meshes"]),
               "corners": sum(m["corners"] for m in scene["meshes"]),
               "result_bytes": 12 * scene["frames"] * sum(m["corners"] for m in scene["meshes"]),
               "bvh_bytes": sizes["bvh_bytes"], "estimate_bytes": sizes.get("estimate_bytes"), "scene_file_bytes": os.path.getsize(path)}
        row.update({k: stats[k] for k in ("shots", "rays", "dynamic_rays", "filter_calls", "form_factors", "faces",
                                           "receivers", "residual", "seconds_build", "seconds_visibility",
                                           "seconds_form_factors", "seconds_bookkeeping", "seconds_total",
                                           "seconds_shots", "seconds_shots_all", "seconds_read", "peak_mib")})
        rows.append(row)
        print("%s %s: %d faces, %d frames, %.2f s shots, %d rays, %.0f MiB peak, BVH %.0f MiB" % (
            args.name, label, row["faces"], row["frames"], row["seconds_shots"], row["rays"], row["peak_mib"],
            row["bvh_bytes"] / 2 ** 20), flush=True)
    benchlib.save_json(args.out, args.name, {"shots": args.shots, "patch_faces": args.patch_faces,
                                             "repeats": args.repeats, "rows": rows})


main()
