"""How small a bake's per-frame results can be stored (the issue on compact storage): for each mesh
of a solved scene, the elements (a vertex where its corners agree in every frame, else a corner)
and what two ways of storing them over time need within an error bound on every frame:

/usr/bin/python3 bench/compact_storage.py --scene door.animrad --results R.bin --out OUT --name door \
    [--bounds 0.002,0.01]

- a basis alone: the fewest images (uncentred SVD over the frames) whose per-frame weights
  rebuild every frame within the bound;
- the add-on's compact storage (addon/compact_storage.py): at most MAX_IMAGES images, plus the
  elements the images cannot hold stored in every frame, the count that stores least.

The bound is relative RMS over the mesh's corners against the mesh's RMS level over all frames.
Stored values are counted against one value per corner per frame (what a bake writes per frame):
images x elements + weights + per-frame elements; "display terms" are the element values the
display sums in a frame. Writes OUT/compact_storage_NAME.json.
"""
import argparse
import os

import numpy as np

import benchlib

compact_storage = benchlib.addon_module("compact_storage")


def basis_size(values, bound):
    """The fewest uncentred SVD components reconstructing every frame within bound of the level."""
    frames = values.shape[0]
    x = values.reshape(frames, -1).astype(np.float64)
    energy = np.einsum("ij,ij->i", x, x)
    level = np.sqrt(energy.mean() / x.shape[1])
    if level == 0:
        return 0, 0.0
    gram = x @ x.T
    eigenvalues, vectors = np.linalg.eigh(gram)
    order = np.argsort(eigenvalues)[::-1]
    eigenvalues, vectors = np.clip(eigenvalues[order], 0, None), vectors[:, order]
    captured = np.zeros(frames)
    for k in range(frames + 1):
        error = np.sqrt(np.clip(energy - captured, 0, None) / x.shape[1]) / level
        if error.max() <= bound or k == frames:
            return k, float(error.max())
        captured += vectors[:, k] ** 2 * eigenvalues[k]
    return frames, 0.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", required=True)
    parser.add_argument("--results", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--bounds", default="0.002,0.01")
    args = parser.parse_args()
    scene = benchlib.read_scene(args.scene)
    results = benchlib.read_results(args.results)
    bounds = [float(b) for b in args.bounds.split(",")]
    totals = {"per_corner": 0, **{"%s %g" % (what, b): 0 for b in bounds
                                  for what in ("basis", "compact", "display terms")}}
    rows = []
    for mesh, values in zip(scene["meshes"], results):
        frames, corners = values.shape[:2]
        elements = compact_storage.elements([values], mesh["corner_vertex"])
        count = len(elements.corners)
        row = {"mesh": mesh["name"], "corners": corners, "elements": count, "frames": frames,
               "moves": mesh["positions_per_frame"], "bounds": {}}
        totals["per_corner"] += frames * corners
        for bound in bounds:
            k, error = basis_size(values, bound)
            compact = compact_storage.compress(values[:, elements.first_corner, :], elements.corners, bound)
            images, kept = compact.images.shape[0], len(compact.kept)
            row["bounds"][bound] = {"basis_images": k, "basis_error": error,
                                    "basis_stored": min(k * count + frames * k, frames * count),
                                    "images": images, "per_frame_elements": kept,
                                    "stored": compact.stored_values(), "largest_error": float(compact.errors.max())}
            totals["basis %g" % bound] += row["bounds"][bound]["basis_stored"]
            totals["compact %g" % bound] += compact.stored_values()
            totals["display terms %g" % bound] += images * count + (kept > 0) * count
        rows.append(row)
        print("%-28s %7d corners -> %7d elements%s; %s" % (
            mesh["name"][:28], corners, count, " (moves)" if row["moves"] else "",
            "; ".join("%g: basis %d images, compact %d images + %d elements a frame (error %.2g)" % (
                b, r["basis_images"], r["images"], r["per_frame_elements"], r["largest_error"])
                for b, r in row["bounds"].items())))
    for bound in bounds:
        print("bound %g: of one value per corner per frame, basis %.4f, compact %.4f; the display sums "
              "%d element values a frame" % (bound, totals["basis %g" % bound] / totals["per_corner"],
                                             totals["compact %g" % bound] / totals["per_corner"],
                                             totals["display terms %g" % bound]))
    os.makedirs(args.out, exist_ok=True)
    benchlib.save_json(args.out, "compact_storage_" + args.name,
                       {"scene": args.scene, "meshes": rows, "totals": totals})


if __name__ == "__main__":
    main()
