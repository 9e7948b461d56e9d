"""Where the time of a bake goes (measure 6): one headless bake of a .blend by bake.py and one solve of
its exported scene file by the animrad CLI with the same options (--patch-faces is the CLI's alone:
the bake leaves the shooting patches to the library, whose default is 1).

/usr/bin/python3 bench/where_time.py --build B --out OUT --blend door.blend --scene door.animrad \
    --shots 200 [--patch-faces 1] [--repeats 3]

bake.py's stats give the export from Blender, the solve and the write-back (attributes and saving
the .blend); the library's stats split the solve into setup (receivers, samples, Embree BVHs),
form factors, ray queries and bookkeeping. Medians of --repeats. Writes OUT/where_time.json.
"""
import argparse
import json
import os
import subprocess
import time

import benchlib


def bake(args, folder):
    stats_path = os.path.join(folder, "bake_stats.json")
    command = ["blender", "-b", args.blend, "--python-exit-code", "1", "-P",
               os.path.join(benchlib.REPOSITORY, "bake.py"), "--", "--output", os.path.join(folder, "baked.blend"),
               "--max-shots", str(args.shots), "--samples", "16", "--no-ambient",
               "--threads", str(benchlib.THREADS), "--tolerance", "0", "--stats", stats_path]
    started = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True,
                   env=dict(os.environ, ANIMRAD_LIBRARY=os.path.join(os.path.abspath(args.build), "libanimrad.so")))
    stats = json.load(open(stats_path))
    stats["seconds_blender_process"] = time.perf_counter() - started
    stats.pop("history", None)
    return stats


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--blend", required=True)
    parser.add_argument("--scene", required=True)
    parser.add_argument("--shots", type=int, required=True)
    parser.add_argument("--patch-faces", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    folder = os.path.join(args.out, "where")
    os.makedirs(folder, exist_ok=True)
    bakes = [bake(args, folder) for _ in range(args.repeats)]
    solve = benchlib.median_run(args.repeats, lambda: benchlib.run_animrad(
        args.build, args.scene, max_shots=args.shots, patch_faces=args.patch_faces))
    keys = ("export_seconds", "solve_seconds", "write_seconds", "seconds_blender_process")
    result = {"shots": args.shots, "patch_faces": args.patch_faces, "repeats": args.repeats,
              "bake": {k: benchlib.median([b[k] for b in bakes]) for k in keys},
              "bake_frames": bakes[0]["frames"], "bake_faces": bakes[0]["faces"],
              "solve": {k: solve[k] for k in ("seconds_read", "seconds_build", "seconds_bvh", "seconds_form_factors",
                                              "seconds_visibility", "seconds_bookkeeping", "seconds_total",
                                              "shots", "rays", "frames", "faces", "receivers")}}
    benchlib.save_json(args.out, "where_time", result)
    print("where time goes: %s" % json.dumps(result))


main()
