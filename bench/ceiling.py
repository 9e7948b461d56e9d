"""Ray throughput against the Embree packet ceiling (measure 4) on labelled scene files:

/usr/bin/python3 bench/ceiling.py --build B --out OUT --scenes "door, 1 frame=F1,door, 40 frames=F40" \
    --shots 30 [--repeats 3]

Runs bench_ceiling (see its header) on each scene and writes OUT/ceiling.json, a list of its JSON
lines with the label added.
"""
import json
import os
import subprocess

import benchlib


def main():
    args, scenes = benchlib.scene_series_arguments(__doc__.splitlines()[0])
    rows = []
    for label, path in scenes:
        command = [os.path.join(args.build, "bench_ceiling"), path, "--shots", str(args.shots), "--patch-faces",
                   str(args.patch_faces), "--threads", str(benchlib.THREADS), "--repeats", str(args.repeats)]
        row = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
        row["label"] = label
        rows.append(row)
        print("ceiling %s: solver %.2f M rays/s, library replay %.2f M, ceiling %.2f M" % (
            label, row["solver_rate_shots"] / 1e6, row["library_rate"] / 1e6, row["ceiling_rate"] / 1e6), flush=True)
    benchlib.save_json(args.out, "ceiling", rows)


main()
