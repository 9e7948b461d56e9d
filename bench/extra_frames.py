"""The paper's headline experiment on the synthetic door scene: the same shot budget for 1, 10, 40
and 100 frames, and the cost of each extra frame in time and in rays, relative to one frame.

/usr/bin/python3 bench/extra_frames.py [--build build] [--wall 40] [--shots 200] [--repeats 3]
    [--threads 2] [--output docs/images/extra_frames.png]

Prints a Markdown table (medians of the repeats) and writes a plot. Uses build/bench_solver.
"""
import argparse
import json
import statistics
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def run(build, wall, frames, shots, threads):
    command = [f"{build}/bench_solver", "--scene", "door", "--wall", str(wall), "--frames", str(frames),
               "--shots", str(shots), "--threads", str(threads)]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build")
    parser.add_argument("--wall", type=int, default=40)
    parser.add_argument("--shots", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--frames", default="1,10,40,100")
    parser.add_argument("--output", default="docs/images/extra_frames.png")
    args = parser.parse_args()
    rows = []
    for frames in [int(f) for f in args.frames.split(",")]:
        runs = [run(args.build, args.wall, frames, args.shots, args.threads) for _ in range(args.repeats)]
        seconds = statistics.median(r["seconds_total"] - r["seconds_build"] for r in runs)
        rows.append({"frames": frames, "seconds": seconds, "rays": runs[0]["rays"],
                     "dynamic_rays": runs[0]["dynamic_rays"], "filter_calls": runs[0]["filter_calls"],
                     "dynamic_shots": runs[0]["dynamic_shots"], "triangles": runs[0]["triangles"]})
    base = rows[0]
    print(f"door scene, {base['triangles']} triangles, {args.shots} shots, {args.threads} threads, "
          f"median of {args.repeats}\n")
    print("| frames | solve s | rays | dynamic rays | filter calls | extra frame, time | extra frame, rays |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for row in rows:
        extra = row["frames"] - base["frames"]
        time_share = (row["seconds"] - base["seconds"]) / (extra * base["seconds"]) if extra else 0.0
        ray_share = (row["rays"] - base["rays"]) / (extra * base["rays"]) if extra else 0.0
        row["time_share"], row["ray_share"] = time_share, ray_share
        print(f"| {row['frames']} | {row['seconds']:.2f} | {row['rays']} | {row['dynamic_rays']} | "
              f"{row['filter_calls']} | {100 * time_share:.1f} % | {100 * ray_share:.1f} % |")
    figure, axis = plt.subplots(figsize=(6, 3.5))
    frames = [r["frames"] for r in rows]
    axis.plot(frames, [r["seconds"] / base["seconds"] for r in rows], "o-", label="solve time")
    axis.plot(frames, [r["rays"] / base["rays"] for r in rows], "s-", label="rays traced")
    axis.plot(frames, frames, ":", color="gray", label="one solve per frame")
    axis.set_xlabel("frames")
    axis.set_ylabel("relative to one frame")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.legend()
    axis.set_title("Cost of frames, same shots (door scene)")
    figure.tight_layout()
    figure.savefig(args.output, dpi=120)
    print(f"\nplot: {args.output}")


main()
