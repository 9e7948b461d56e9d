"""Cycles bakes of every mesh's corners for the benchmarks (runs inside Blender; uses tools/cycles_bake.py):

    blender -b SCENE.blend -P bench/cycles_runs.py -- --out OUT --name door --interior-frame 20 \
        --bake 1024:20:7 --bake 16:20+21:0 ...

Each --bake is SAMPLES:FRAMES:SEED with FRAMES the scene frame numbers joined by '+'. Every bake
writes OUT/cycles/NAME_sSAMPLES_fFRAMES_seedSEED_DIGEST.npz (cycles_bake.save's format; DIGEST: of
the .blend file) and its time to a .json beside it; an existing file is kept (the reference is
expensive), so delete the folder after changing the scene or the bake settings. It also writes
OUT/cycles/NAME_interior.npz: cycles_bake.interior_corners (margin 5 cm) at --interior-frame, the
corners away from creases and contacts where a comparison with Cycles is meaningful.
"""
import argparse
import hashlib
import json
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import cycles_bake  # noqa: E402


def blend_digest():
    digest = hashlib.sha256()
    with open(bpy.data.filepath, "rb") as file:
        digest.update(file.read())
    return digest.hexdigest()[:12]


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="cycles_runs.py")
    parser.add_argument("--out", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--bake", action="append", required=True, help="SAMPLES:FRAMES:SEED")
    parser.add_argument("--interior-frame", type=int, default=None, help="[the current frame]")
    parser.add_argument("--interior-margin", type=float, default=0.05)
    arguments = parser.parse_args(argv)
    folder = os.path.join(arguments.out, "cycles")
    os.makedirs(folder, exist_ok=True)
    objects = [o.name for o in bpy.context.scene.objects if o.type == "MESH" and not o.hide_render]
    digest = blend_digest()
    interior_path = os.path.join(folder, "%s_interior_%s.npz" % (arguments.name, digest))
    if not os.path.exists(interior_path):
        if arguments.interior_frame is not None:
            bpy.context.scene.frame_set(arguments.interior_frame)
        interior = cycles_bake.interior_corners(objects, arguments.interior_margin)
        cycles_bake.save(interior_path, {}, [bpy.context.scene.frame_current],
                         {(name, "interior"): mask for name, mask in interior.items()})
    for bake in arguments.bake:
        samples, frames, seed = bake.split(":")
        frame_list = [int(f) for f in frames.split("+")]
        stem = os.path.join(folder, "%s_s%s_f%s_seed%s_%s" % (arguments.name, samples, frames, seed, digest))
        if os.path.exists(stem + ".npz") and os.path.exists(stem + ".json"):
            print("cycles %s: kept %s.npz" % (arguments.name, stem), flush=True)
            continue
        started = time.perf_counter()
        values = cycles_bake.bake_corners(objects, frame_list, int(samples), seed=int(seed))
        seconds = time.perf_counter() - started
        cycles_bake.save(stem + ".npz", values, frame_list)
        with open(stem + ".json", "w", encoding="utf-8") as file:
            json.dump({"samples": int(samples), "frames": frame_list, "seed": int(seed), "seconds": seconds,
                       "seconds_per_frame": seconds / len(frame_list), "npz": stem + ".npz",
                       "corners": sum(int(v.shape[1]) for v in values.values())}, file)
        print("cycles %s: %s samples, frames %s: %.1f s" % (arguments.name, samples, frames, seconds), flush=True)


main()
