"""How small a bake's per-frame results can be stored (the issue on compact storage): for each mesh
of a solved scene, how many values its corners need per frame where a vertex's corners share one
value, and how many per-element images a temporal basis needs to stay within an error bound on
every frame. A study for the storage design, on the results as the CLI writes them:

/usr/bin/python3 bench/compact_storage.py --scene door.animrad --results R.bin --out OUT --name door \
    [--bounds 0.002,0.01]

Per mesh and bound: K, the fewest images whose per-frame weights reconstruct every frame within
the bound (relative RMS over the mesh's values, against the RMS level of the mesh over all frames;
uncentred SVD through the frames' Gram matrix, exact in double), and the stored values against one
value per corner per frame: (K images + F x K weights) / (F x corners), with the images per vertex
where the vertex's corners agree in every frame. Writes OUT/compact_storage_NAME.json.
"""
import argparse
import os

import numpy as np

import benchlib


def shared_vertices(values, corner_vertex):
    """Per mesh: the values one per vertex needs where all the vertex's corners agree in every
    frame (values (F, C, 3)), else one per corner: (stored elements, corners)."""
    corners = values.shape[1]
    used = corner_vertex >= 0
    order = np.argsort(corner_vertex[used], kind="stable")
    vertex = corner_vertex[used][order]
    flat = values[:, used, :][:, order, :].transpose(1, 0, 2).reshape(int(used.sum()), -1)
    starts = np.flatnonzero(np.r_[True, vertex[1:] != vertex[:-1]])
    same = np.ones(len(vertex), dtype=bool)
    same[1:] = np.all(flat[1:] == flat[:-1], axis=1) | (vertex[1:] != vertex[:-1])
    agree = np.logical_and.reduceat(same, starts)
    sizes = np.diff(np.r_[starts, len(vertex)])
    return int(agree.sum() + sizes[~agree].sum()), corners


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
    rows, totals = [], {"per_corner": 0, **{b: 0 for b in bounds}}
    for mesh, values in zip(scene["meshes"], results):
        frames, corners = values.shape[:2]
        elements, _ = shared_vertices(values, mesh["corner_vertex"])
        row = {"mesh": mesh["name"], "corners": corners, "stored_elements": elements, "frames": frames,
               "moves": mesh["positions_per_frame"], "bounds": {}}
        totals["per_corner"] += frames * corners
        for bound in bounds:
            k, error = basis_size(values, bound)
            stored = min(k * elements + frames * k, frames * elements)
            row["bounds"][bound] = {"images": k, "error": error, "stored": stored}
            totals[bound] += stored
        rows.append(row)
        print("%-28s %7d corners -> %7d elements%s; %s" % (
            mesh["name"][:28], corners, elements, " (moves)" if row["moves"] else "",
            ", ".join("%g: %d images (%.2g)" % (b, r["images"], r["error"]) for b, r in row["bounds"].items())))
    for bound in bounds:
        print("bound %g: %.4f of one value per corner per frame" % (bound, totals[bound] / totals["per_corner"]))
    os.makedirs(args.out, exist_ok=True)
    benchlib.save_json(args.out, "compact_storage_" + args.name,
                       {"scene": args.scene, "meshes": rows, "totals": {str(k): v for k, v in totals.items()}})


if __name__ == "__main__":
    main()
