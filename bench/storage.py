"""What a bake's storage costs the user against its frame count: every frame as it is, and compact
storage (addon/compact_storage.py) within a bound. For each case, the same solve (a results file of
the animrad CLI for the case's .blend) is imported both ways; measured per file: its size, the
write-back and save of the import, loading it and saving a copy, the display's evaluation per frame
(every object, every frame in turn, as an animation render does) and, with a window under Xvfb,
the viewport's playback rate in Solid mode (bench/storage_in_blender.py), beside that of Blender's
default cube, the most this machine's drawing allows; and compact storage's largest error at the
measured frames against every frame as it is, on what the two files' displays show. The two kinds run side by side in one run,
so their ratios hold on a busy machine.

/usr/bin/python3 bench/storage.py --out OUT --bound 0.002 --playback-seconds 20 \\
    --case door_f40=door.blend:r40.bin --case door_f250=door250.blend:r250.bin ...

(door250.blend: bench/make_variant.py door FRAMES=250; r250.bin: `animrad door250.animrad
--max-shots 100 --ambient --results r250.bin` on its --export-scene.) Writes OUT/storage.json and
OUT/storage.png (with the rows of other cases measured into OUT before); --reuse measures an earlier run's files again (the playback on an idle machine).
"""
import argparse
import json
import os
import re
import shutil
import subprocess

import numpy as np

import benchlib

IN_BLENDER = os.path.join(benchlib.REPOSITORY, "bench", "storage_in_blender.py")
# What the display shows at given frames, read without the add-on (the tests' reader).
DISPLAY_VALUES = os.path.join(benchlib.REPOSITORY, "tests", "blender", "scripts", "display_values.py")
KINDS = {"per_frame": ("--storage-bound", "0"), "compact": ("--storage-bound", None)}  # None: --bound


def blender(*arguments, window=False):
    command = ["blender", *arguments]
    if window:
        command = ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", *command]
    process = subprocess.run(command, capture_output=True, text=True, timeout=3600)
    if process.returncode != 0:
        raise SystemExit("failed: %s\n%s\n%s" % (" ".join(command), process.stdout[-3000:], process.stderr[-3000:]))
    return process.stdout


def measure(args, name, blend, results, kind):
    folder = os.path.join(args.out, name)
    os.makedirs(folder, exist_ok=True)
    baked = os.path.join(folder, kind + ".blend")
    written = benchlib.load_json(folder, kind + "_written") if args.reuse and os.path.exists(baked) else None
    if written is None:  # import the solve
        options = [str(args.bound) if option is None else option for option in KINDS[kind]]
        printed = blender("-b", blend, "-P", os.path.join(benchlib.REPOSITORY, "bake.py"), "--", "--import-results",
                          results, "--output", baked, "--no-viewing", *options)
        written = {"write_seconds": float(re.search(r"write ([0-9.]+) s", printed).group(1))}
        benchlib.save_json(folder, kind + "_written", written)
    row = {"case": name, "kind": kind, **written}
    report = os.path.join(folder, kind + "_measured.json")
    blender("-b", "--factory-startup", baked, "-P", IN_BLENDER, "--", report, os.path.join(folder, "copy.blend"))
    with open(report, encoding="utf-8") as file:
        row.update(json.load(file))
    blender("-b", "--factory-startup", baked, "-P", DISPLAY_VALUES, "--", os.path.join(folder, kind + "_shown.npz"),
            *map(str, row.pop("measured_frames")))
    if args.playback_seconds > 0 and shutil.which("xvfb-run"):
        played = os.path.join(folder, kind + "_played.json")
        blender("--factory-startup", baked, "-P", IN_BLENDER, "--", played, os.path.join(folder, "copy.blend"),
                str(args.playback_seconds), window=True)
        with open(played, encoding="utf-8") as file:
            row["playback_fps"] = json.load(file)["playback_fps"]
    os.remove(os.path.join(folder, "copy.blend"))
    print("%-10s %-9s %4d frames: %8.2f MB, write %6.2f s, load %5.2f s, save %5.2f s, display %6.1f ms a frame%s"
          % (name, kind, row["frames"], row["bytes"] / 1e6, row["write_seconds"], row["load_seconds"],
             row["save_seconds"], 1000 * row["evaluation_seconds_per_frame"],
             ", playback %.1f fps" % row["playback_fps"] if "playback_fps" in row else ""), flush=True)
    return row


def largest_error(args, name, levels):
    """Compact storage's largest error over the measured frames, against every frame as it is: per
    object and display layer, each frame's RMS error over the corners relative to the layer's RMS
    level over all frames, levels (the bound's measure, on what the two files' displays show)."""
    folder = os.path.join(args.out, name)
    with np.load(os.path.join(folder, "per_frame_shown.npz")) as exact, \
            np.load(os.path.join(folder, "compact_shown.npz")) as compact:
        if sorted(exact.files) != sorted(compact.files):
            raise SystemExit("%s: the two files show different objects or layers" % name)
        worst = 0.0
        for layer in {key.rsplit("|", 1)[0] for key in exact.files}:
            keys = [key for key in exact.files if key.rsplit("|", 1)[0] == layer]
            level = levels[layer]
            if level > 0:
                worst = max(worst, max(np.sqrt(np.mean((compact[key].astype(np.float64) - exact[key]) ** 2))
                                       for key in keys) / level)
    print("%-10s compact storage's largest error: %.5f %% of the level" % (name, 100 * worst), flush=True)
    return worst


def default_cube_playback(args):
    """The playback rate of Blender's default scene in the same window: what drawing alone allows."""
    folder = os.path.join(args.out, "default_cube")
    os.makedirs(folder, exist_ok=True)
    cube = os.path.join(folder, "default_cube.blend")
    blender("-b", "--factory-startup", "--python-expr",
            "import bpy; bpy.ops.wm.save_as_mainfile(filepath=%r)" % cube)
    played = os.path.join(folder, "played.json")
    blender("--factory-startup", cube, "-P", IN_BLENDER, "--", played, os.path.join(folder, "copy.blend"),
            str(args.playback_seconds), window=True)
    with open(played, encoding="utf-8") as file:
        fps = json.load(file)["playback_fps"]
    print("default cube: playback %.1f fps" % fps, flush=True)
    return fps


def plot(args, rows, cube_fps):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, (size, rate) = plt.subplots(1, 2, figsize=(10, 4))
    for kind, label in (("per_frame", "every frame as it is"), ("compact", "compact, bound %g" % args.bound)):
        mine = sorted((r for r in rows if r["kind"] == kind), key=lambda r: r["frames"])
        frames = [r["frames"] for r in mine]
        size.plot(frames, [r["bytes"] / 1e6 for r in mine], "o-", label=label)
        if all("playback_fps" in r for r in mine):
            rate.plot(frames, [r["playback_fps"] for r in mine], "o-", label=label + ": playback (Solid)")
        rate.plot(frames, [1 / r["evaluation_seconds_per_frame"] for r in mine], "s--",
                  label=label + ": display evaluation")
    for axes in (size, rate):
        axes.set_xscale("log")
        axes.set_xlabel("frames")
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=8)
    size.set_yscale("log")
    rate.set_yscale("log")  # every frame as it is falls below 1 frame a second
    size.set_ylabel(".blend size (MB)")
    rate.axhline(24, color="black", linestyle=":")
    if cube_fps is not None:
        rate.axhline(cube_fps, color="grey", linestyle="-.", label="Blender's default cube: playback")
        rate.legend(fontsize=8)
    rate.set_ylabel("frames per second")
    figure.suptitle("The bake's storage against its frame count")
    figure.tight_layout()
    figure.savefig(os.path.join(args.out, "storage.png"), dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--case", action="append", required=True, metavar="NAME=BLEND:RESULTS")
    parser.add_argument("--bound", type=float, default=0.002)
    parser.add_argument("--playback-seconds", type=float, default=20.0)
    parser.add_argument("--reuse", action="store_true",
                        help="measure the files an earlier run of the same OUT imported (its write times) again")
    args = parser.parse_args()
    earlier = benchlib.load_json(args.out, "storage") or {"rows": []}
    names = [case.split("=", 1)[0] for case in args.case]
    rows = [row for row in earlier["rows"] if row["case"] not in names]  # other cases of OUT stay
    cube_fps = earlier.get("default_cube_playback_fps")
    if args.playback_seconds > 0 and shutil.which("xvfb-run"):
        cube_fps = default_cube_playback(args)
    for case in args.case:
        name, paths = case.split("=", 1)
        blend, results = paths.split(":", 1)
        measured = {kind: measure(args, name, os.path.abspath(blend), os.path.abspath(results), kind)
                    for kind in KINDS}  # side by side
        levels = measured["per_frame"].pop("levels")
        measured["compact"].pop("levels")
        measured["compact"]["largest_error"] = largest_error(args, name, levels)
        rows += measured.values()
    benchlib.save_json(args.out, "storage", {"bound": args.bound, "rows": rows,
                                             "default_cube_playback_fps": cube_fps})
    plot(args, rows, cube_fps)


if __name__ == "__main__":
    main()
