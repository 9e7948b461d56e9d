"""What the add-on's presets leave in a bake: each scene solved as each preset bakes it (its
tolerance, the ambient term on, the library's patches and links) against the same scene converged
(tolerance 1e-6, no ambient term), which is the fine answer of the library's own model:

/usr/bin/python3 bench/preset_error.py --build B --out OUT \
    --case cornell=cornell.animrad --case apartment=apartment.animrad ... [--reference-tolerance 1e-6]

The presets are read from addon/presets/. Over the corners of every mesh (emitters left out, as
benchlib.corner_masks), per preset: relative RMS at the worst frame (benchlib.relative_rms_per_frame),
bias (sum of differences over sum of the reference) at the worst frame, and the mesh whose own bias is
largest among meshes at least 1 % as bright as the brightest; shots and shot-loop time beside the
reference's. Writes OUT/preset_error.json and OUT/preset_error.png; the reference solves are kept in
OUT/NAME_reference.bin.
"""
import glob
import os
import re

import numpy as np

import benchlib

PRESET_FOLDER = os.path.join(benchlib.REPOSITORY, "addon", "presets")
DIM_MESH = 0.01  # meshes darker than this share of the brightest mesh are not ranked


def presets():
    """(name, tolerance, ambient) of each preset file, by tolerance, largest first."""
    found = []
    for path in glob.glob(os.path.join(PRESET_FOLDER, "*.py")):
        text = open(path, encoding="utf-8").read()
        tolerance = float(re.search(r"settings\.tolerance = ([0-9.e-]+)", text).group(1))
        ambient = re.search(r"settings\.ambient = (True|False)", text).group(1) == "True"
        found.append((os.path.splitext(os.path.basename(path))[0], tolerance, ambient))
    return sorted(found, key=lambda preset: -preset[1])


def errors(scene, results, reference):
    masks = benchlib.corner_masks(scene)
    values, truth = benchlib.stack(results, masks), benchlib.stack(reference, masks)
    rms = benchlib.relative_rms_per_frame(values, truth)
    bias = (values - truth).sum(axis=(1, 2)) / truth.sum(axis=(1, 2))
    means = [float(r[:, m].mean()) if m.any() else 0.0 for r, m in zip(reference, masks)]
    worst_name, worst_bias = None, 0.0
    for mesh, result, truth_mesh, mask, mean in zip(scene["meshes"], results, reference, masks, means):
        if mean < DIM_MESH * max(means):
            continue
        mesh_bias = float(result[:, mask].sum() / truth_mesh[:, mask].sum() - 1)
        if abs(mesh_bias) >= abs(worst_bias):
            worst_name, worst_bias = mesh["name"], mesh_bias
    frame = int(np.argmax(rms))
    return {"relative_rms": float(rms[frame]), "bias": float(bias[np.argmax(np.abs(bias))]),
            "worst_mesh": worst_name, "worst_mesh_bias": worst_bias}


def main():
    parser = benchlib.case_parser(__doc__.splitlines()[0])
    parser.add_argument("--reference-tolerance", type=float, default=1e-6)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = {}
    for name, scene_path in benchlib.cases(args):
        scene = benchlib.read_scene(scene_path)
        reference_path = os.path.join(args.out, name + "_reference.bin")
        reference_stats = benchlib.run_animrad(args.build, scene_path, reference_path, patch_faces=0,
                                               tolerance=args.reference_tolerance)
        reference = benchlib.read_results(reference_path)
        rows[name] = {"reference": {k: reference_stats[k] for k in ("shots", "seconds_shots")}, "presets": {}}
        for preset, tolerance, ambient in presets():
            results_path = os.path.join(args.out, name + "_" + preset + ".bin")
            stats = benchlib.run_animrad(args.build, scene_path, results_path, patch_faces=0, tolerance=tolerance,
                                         ambient=ambient)
            row = errors(scene, benchlib.read_results(results_path), reference)
            row.update(tolerance=tolerance, shots=stats["shots"], seconds_shots=stats["seconds_shots"])
            rows[name]["presets"][preset] = row
            os.remove(results_path)
    benchlib.save_json(args.out, "preset_error", {"reference_tolerance": args.reference_tolerance, "cases": rows})
    print("| scene | preset (tolerance) | relative RMS | bias | worst mesh: bias | shots | shot loop |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, row in rows.items():
        for preset, p in row["presets"].items():
            print("| %s | %s (%g) | %.1f %% | %+.1f %% | %s: %+.1f %% | %d | %.1f s |" % (
                name, preset, p["tolerance"], 100 * p["relative_rms"], 100 * p["bias"], p["worst_mesh"],
                100 * p["worst_mesh_bias"], p["shots"], p["seconds_shots"]))
        r = row["reference"]
        print("| %s | converged (%g) | — | — | — | %d | %.1f s |" % (name, args.reference_tolerance, r["shots"],
                                                                   r["seconds_shots"]))
    plot(args, rows)


def plot(args, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = list(rows)
    preset_names = list(next(iter(rows.values()))["presets"])
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    width = 0.8 / len(preset_names)
    measures = (("relative_rms", "relative RMS, all corners (%)"), ("worst_mesh_bias", "worst mesh's |bias| (%)"))
    for axis, (key, label) in zip(axes, measures):
        for k, preset in enumerate(preset_names):
            axis.bar([i + (k - (len(preset_names) - 1) / 2) * width for i in range(len(names))],
                     [100 * abs(rows[n]["presets"][preset][key]) for n in names], width,
                     label="%s (tolerance %g)" % (preset, rows[names[0]]["presets"][preset]["tolerance"]))
        axis.set_xticks(range(len(names)), names)
        axis.set_ylabel(label)
    axes[0].legend()
    figure.suptitle("What each preset leaves against the converged bake, worst frame")
    figure.tight_layout()
    figure.savefig(os.path.join(args.out, "preset_error.png"), dpi=100)


if __name__ == "__main__":
    main()
