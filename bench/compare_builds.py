"""Two builds of the CLI side by side on the same scene files, runs interleaved so that both see the
same machine load (a change's before and after, docs/BENCHMARKS.md):

/usr/bin/python3 bench/compare_builds.py --old BUILD_A --new BUILD_B \
    --scenes 1=door_f1.animrad,40=door.animrad --shots 200 [--patch-faces 1] [--repeats 3]

For every scene and build: the median (by shot-loop time) of --repeats solves, with 2 threads: the
shot loop and ray-query seconds, the rays, the rays that reached dynamic geometry and the
experimental filter counter per dynamic ray; with a 1-frame scene labelled 1, an extra frame's
share of the shot-loop time, (X(N) - X(1)) / ((N - 1) X(1)). Prints a Markdown table.
"""
import argparse

import benchlib


def main():
    parser = argparse.ArgumentParser(prog="compare_builds.py")
    parser.add_argument("--old", required=True)
    parser.add_argument("--new", required=True)
    parser.add_argument("--scenes", required=True, help="LABEL=PATH,... (label: the frame count)")
    parser.add_argument("--shots", type=int, default=200)
    parser.add_argument("--patch-faces", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    scenes = [item.split("=", 1) for item in args.scenes.split(",")]
    builds = (("old", args.old), ("new", args.new))
    runs = {(label, name): [] for label, _ in scenes for name, _ in builds}
    for _ in range(args.repeats):
        for label, path in scenes:
            for name, build in builds:
                runs[(label, name)].append(benchlib.run_animrad(build, path, max_shots=args.shots,
                                                                patch_faces=args.patch_faces))
    chosen = {key: sorted(values, key=lambda s: s["seconds_shots"])[len(values) // 2] for key, values in runs.items()}
    print("| frames | build | shot loop s | ray queries s | rays | dynamic rays | filter counter | per dynamic ray "
          "| extra frame, time |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for label, _ in scenes:
        for name, _ in builds:
            s = chosen[(label, name)]
            one = chosen.get(("1", name))
            frames = int(label)
            share = "n/a"
            if one and frames > 1:
                share = "%.1f %%" % (100 * (s["seconds_shots"] - one["seconds_shots"]) /
                                     ((frames - 1) * one["seconds_shots"]))
            per_ray = s["filter_calls"] / s["dynamic_rays"] if s["dynamic_rays"] else 0
            print("| %s | %s | %.2f | %.2f | %d | %d | %d | %.2f | %s |" % (
                label, name, s["seconds_shots"], s["seconds_visibility"], s["rays"], s["dynamic_rays"],
                s["filter_calls"], per_ray, share))


main()
