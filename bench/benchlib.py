"""Shared pieces of the benchmark scripts (pure Python + numpy; nothing here touches bpy).

- reading scene files and results files (docs/scene-format.md) into numpy arrays;
- which corners a measure looks at (non-emitting; static for flicker);
- the error and flicker measures;
- running the animrad CLI under /usr/bin/time -v (peak memory) and taking medians;
- the JSON files every step leaves in the bench output folder, read by report.py.
"""
import argparse
import hashlib
import importlib.util
import json
import os
import re
import statistics
import struct
import subprocess
import tempfile

import numpy as np

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
THREADS = 2


def addon_module(name):
    """One of the add-on's pure-data modules, loaded from its file (the add-on package needs bpy)."""
    spec = importlib.util.spec_from_file_location("animrad_" + name, os.path.join(REPOSITORY, "addon", name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_results_file = addon_module("results_file")


# --- files ------------------------------------------------------------------------------------

class _Reader:
    def __init__(self, data):
        self.data, self.offset = data, 0

    def take(self, fmt):
        values = struct.unpack_from("<" + fmt, self.data, self.offset)
        self.offset += struct.calcsize("<" + fmt)
        return values

    def name(self):
        (length,) = self.take("I")
        text = self.data[self.offset:self.offset + length].decode("utf-8")
        self.offset += length
        return text

    def array(self, dtype):
        (count,) = self.take("Q")
        values = np.frombuffer(self.data, dtype, count, self.offset)
        self.offset += count * np.dtype(dtype).itemsize
        return values


def read_scene(path):
    """The meshes of a scene file: name, counts, whether positions are per frame, the face and the
    vertex of every corner, which faces emit in any frame, and the presence array (None: every frame)."""
    with open(path, "rb") as file:
        reader = _Reader(file.read())
    magic, version, frames, mesh_count, light_count = reader.take("8sIIII")
    if magic != b"ANIMRAD\0" or version != 1:
        raise ValueError("%s is not a version 1 scene file" % path)
    meshes = []
    for _ in range(mesh_count):
        name = reader.name()
        vertices, triangles, corners, faces, flags = reader.take("IIIII")
        triangle_vertices = reader.array("<u4")
        triangle_corners = reader.array("<u4").reshape(-1, 3)
        triangle_faces = reader.array("<u4")
        reader.array("<f4")  # positions
        reader.array("<f4")  # corner normals
        reader.array("<f4")  # reflectance
        emission = reader.array("<f4")
        presence = reader.array("u1")
        corner_face = np.full(corners, -1, dtype=np.int64)
        corner_face[triangle_corners.ravel()] = np.repeat(triangle_faces, 3)
        corner_vertex = np.full(corners, -1, dtype=np.int64)
        corner_vertex[triangle_corners.ravel()] = triangle_vertices
        emitting = np.zeros(faces, dtype=bool)
        if emission.size:
            emitting = (emission.reshape(-1, faces, 3) > 0).any(axis=(0, 2))
        meshes.append({"name": name, "vertices": vertices, "triangles": triangles, "corners": corners,
                       "faces": faces, "positions_per_frame": bool(flags & 1), "corner_face": corner_face,
                       "corner_vertex": corner_vertex, "emitting_faces": emitting, "presence": presence if presence.size else None})
    return {"frames": frames, "meshes": meshes, "lights": light_count}


def read_results(path, incoming=False):
    """animrad --results: per mesh, a float32 array (frames, corners, 3) of the outgoing radiance
    (incoming: of the incoming light); ValueError unless the file is complete (addon/results_file.py
    reads it, for bake.py --import-results too). Also tools/compare_results.py's reader."""
    _frames, radiance, light = _results_file.read(path)
    return light if incoming else radiance


# --- measures ---------------------------------------------------------------------------------

def corner_masks(scene, static_only=False):
    """Per mesh, the corners a measure looks at: corners of faces that never emit (an emitter's
    corner is dominated by its own emission), of meshes present in every frame; static_only keeps
    only meshes whose positions are given once (for flicker: surfaces that do not move)."""
    masks = []
    for mesh in scene["meshes"]:
        mask = mesh["corner_face"] >= 0
        mask[mask] = ~mesh["emitting_faces"][mesh["corner_face"][mask]]
        if mesh["presence"] is not None and not mesh["presence"].all():
            mask[:] = False
        if static_only and mesh["positions_per_frame"]:
            mask[:] = False
        masks.append(mask)
    return masks


def stack(results, masks, frames=None):
    """The selected corners of every mesh as one (frames, corners, 3) array."""
    parts = [r[:, m] if frames is None else r[frames][:, m] for r, m in zip(results, masks)]
    return np.concatenate(parts, axis=1).astype(np.float64)


def relative_rms_per_frame(values, reference):
    """RMS over corners and channels of values - reference, over the reference's mean level, per frame."""
    level = reference.mean(axis=(1, 2))
    return np.sqrt(((values - reference) ** 2).mean(axis=(1, 2))) / level


def flicker(values, reference):
    """RMS of the frame-to-frame change of values minus that of the reference, over the
    reference's mean level: what the eye sees as flicker on surfaces that should change smoothly."""
    if values.shape[0] < 2:
        return float("nan")
    excess = np.diff(values, axis=0) - np.diff(reference, axis=0)
    return float(np.sqrt((excess ** 2).mean()) / reference.mean())


# --- running ----------------------------------------------------------------------------------

def scene_series_arguments(description, named=False):
    """The command line of a step run on a series of labelled scene files (sweep.py, ceiling.py):
    --build, --out, [--name,] --scenes LABEL=FILE,..., --shots, --patch-faces, --repeats; the scenes
    as (label, path) pairs."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--build", required=True)
    parser.add_argument("--out", required=True)
    if named:
        parser.add_argument("--name", required=True)
    parser.add_argument("--scenes", required=True, help="LABEL=FILE,...")
    parser.add_argument("--shots", type=int, required=True)
    parser.add_argument("--patch-faces", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    scenes = [item.partition("=")[::2] for item in args.scenes.split(",")]
    return args, scenes


def case_parser(description):
    """The command line of a step over named scene files: --build, --out and --case NAME=SCENE.animrad
    (repeated); read the cases with cases(args)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--build", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--case", action="append", required=True, metavar="NAME=SCENE.animrad")
    return parser


def cases(args):
    """The (name, scene path) pairs of case_parser's --case options, in order."""
    return [case.partition("=")[::2] for case in args.case]


def scene_run_parser(description):
    """The command line every one-scene step starts with: --build, --out, --name, --scene."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--build", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--scene", required=True)
    return parser


def file_digest(path, *extra):
    digest = hashlib.sha256()
    with open(path, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    for item in extra:
        digest.update(repr(item).encode())
    return digest.hexdigest()[:16]


def timed(command, **kwargs):
    """Runs command under /usr/bin/time -v; returns (stdout, peak resident memory in MiB)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        completed = subprocess.run(["/usr/bin/time", "-v", "-o", report.name] + list(command), check=True,
                                   capture_output=True, text=True, **kwargs)
        match = re.search(r"Maximum resident set size \(kbytes\): (\d+)", report.read())
    return completed.stdout, int(match.group(1)) / 1024.0 if match else float("nan")


def animrad_options(max_shots=0, tolerance=0.0, samples=16, patch_faces=1, mode="simultaneous",
                    ambient=False, overshoot=False, threads=THREADS, links=True, seed=0, whole_faces=False,
                    flat_patches=False):
    options = ["--max-shots", str(max_shots), "--tolerance", repr(tolerance), "--samples", str(samples),
               "--patch-faces", str(patch_faces), "--mode", mode, "--threads", str(threads), "--seed", str(seed)]
    return (options + (["--ambient"] if ambient else []) + (["--overshoot"] if overshoot else []) +
            ([] if links else ["--no-links"]) + (["--whole-faces"] if whole_faces else []) +
            (["--flat-patches"] if flat_patches else []))


def run_animrad(build, scene_path, results_path=None, **options):
    """One solve by the CLI: its stats (without the shot history unless asked) plus peak memory."""
    with tempfile.TemporaryDirectory() as folder:
        stats_path = os.path.join(folder, "stats.json")
        command = [os.path.join(build, "animrad"), scene_path, "--quiet", "--stats", stats_path]
        command += animrad_options(**options)
        if results_path:
            command += ["--results", results_path]
        _, peak = timed(command)
        stats = json.load(open(stats_path))
    stats["peak_mib"] = peak
    stats["seconds_shots"] = stats["seconds_total"] - stats["seconds_build"]
    return stats


def median_run(repeats, run):
    """Runs run() repeats times; the run whose shot-loop time is the median, with every time kept."""
    return median_of([run() for _ in range(repeats)])


def median_of(runs):
    """Of runs' stats, the run whose shot-loop time is the median, with every time kept."""
    ordered = sorted(runs, key=lambda s: s["seconds_shots"])
    chosen = dict(ordered[len(ordered) // 2])
    chosen.pop("history", None)
    chosen["seconds_shots_all"] = [r["seconds_shots"] for r in ordered]
    return chosen


def median(values):
    return statistics.median(values)


# --- output folder ----------------------------------------------------------------------------

def save_json(folder, name, data):
    path = os.path.join(folder, name + ".json")
    with open(path + ".tmp", "w", encoding="utf-8") as file:
        json.dump(data, file, indent=1)
    os.replace(path + ".tmp", path)
    return path


def load_json(folder, name):
    path = os.path.join(folder, name + ".json")
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as file:
        return json.load(file)
