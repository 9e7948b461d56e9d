"""Compact storage of a bake's per-frame light (the design in addon/README.md, "Compact storage";
measured in docs/BENCHMARKS.md): each value stored once per *element* (a vertex where all its
corners agree in every frame, else a corner of its own), and over time a small basis of element
images with a weight per frame and image, plus, for the few elements the basis cannot hold within
the bound, their own value in every frame. Pure data (numpy, no bpy): the write-back and
bench/compact_storage.py use it.

The bound is relative to the light's level: in every frame, the RMS over the mesh's corners of
the stored light's error, in float32 as the display computes it, is at most `bound` times the RMS
of the light over all corners and frames."""
from typing import NamedTuple

import numpy as np

# The display sums at most this many images per frame (its cost grows with the images: Geometry
# Nodes evaluates about 10,000 element values in 0.3 to 0.8 ms an image on this project's machine).
MAX_IMAGES = 16
# Elements per block of the residuals (_residuals): a block's frames fit in a few MB of cache-friendly
# temporaries at 1,000 frames.
_RESIDUAL_BLOCK = 1024


class Elements(NamedTuple):
    of_corner: np.ndarray  # (C,) int64: the element each corner reads
    corners: np.ndarray  # (N,) int64: how many corners each element holds
    first_corner: np.ndarray  # (N,) int64: one corner of each element


class Compact(NamedTuple):
    images: np.ndarray  # (K, N, 3) float32
    weights: np.ndarray  # (F, K) float32
    kept: np.ndarray  # (M,) int64: the elements stored in every frame, ascending
    kept_values: np.ndarray  # (F, M, 3) float32
    errors: np.ndarray  # (F,) float64: each frame's relative RMS error as the display shows it

    def stored_values(self) -> int:
        """RGB values stored: K images, K weights a frame (one value each), M values a frame."""
        frames, images = self.weights.shape
        return images * self.images.shape[1] + frames * images + frames * len(self.kept)


def elements(layers, corner_vertex: np.ndarray) -> Elements:
    """The elements of a mesh's corners: layers a list of (F, C, 3) arrays (front, back, incoming
    light...) that share the map; corner_vertex (C,) the vertex of each corner, -1 for none. Corners
    of a vertex share an element when their values are equal in every layer and frame."""
    vertex = np.asarray(corner_vertex, dtype=np.int64)
    corners = len(vertex)
    order = np.lexsort((np.arange(corners), vertex))
    sorted_vertex = vertex[order]
    new_vertex = np.r_[True, sorted_vertex[1:] != sorted_vertex[:-1]]
    joins = ~new_vertex & (sorted_vertex >= 0)  # the same vertex as the corner before it, so far
    for values in layers:
        for frame in values:  # a frame at a time: no copy of all frames
            ordered = frame[order]
            joins[1:] &= np.all(ordered[1:] == ordered[:-1], axis=1)
    starts = np.flatnonzero(new_vertex)
    agrees = np.logical_and.reduceat(new_vertex | joins, starts)
    opens = new_vertex | ~np.repeat(agrees, np.diff(np.r_[starts, corners]))
    of_corner = np.empty(corners, dtype=np.int64)
    of_corner[order] = np.cumsum(opens) - 1
    count = int(opens.sum())
    first_corner = np.empty(count, dtype=np.int64)
    first_corner[of_corner[::-1]] = np.arange(corners)[::-1]
    return Elements(of_corner, np.bincount(of_corner, minlength=count), first_corner)


def _errors(element_values, compact, weight, level):
    """Each frame's relative RMS error over corners of the float32 reconstruction."""
    frames = element_values.shape[0]
    errors = np.empty(frames)
    for f in range(frames):
        shown = reconstruct(compact, f).astype(np.float64)
        difference = shown - element_values[f]
        errors[f] = np.sqrt(np.einsum("nc,nc,n->", difference, difference, weight) / (3 * weight.sum())) / level
    return errors


def compress(element_values: np.ndarray, weight: np.ndarray, bound: float, max_images: int = MAX_IMAGES) -> Compact:
    """The smallest storage within the bound (module docstring) with at most max_images images:
    element_values (F, N, 3) the light of each element, weight (N,) its corners. For each image count
    the basis is the uncentred SVD over frames (eigenvectors of the frames' Gram matrix); the kept
    elements are those of largest residual, the fewest that bring every frame within the bound; the
    basis is then fitted again to the other elements, and the kept ones chosen again. The image
    count is the one that stores the least."""
    x = np.ascontiguousarray(element_values, dtype=np.float64)  # so that flat and x's blocks are views
    frames, count = x.shape[:2]
    w = np.asarray(weight, dtype=np.float64)
    flat = x.reshape(frames, -1)
    level = np.sqrt(np.einsum("fnc,fnc,n->", x, x, w) / (3 * w.sum() * frames)) if count else 0.0
    nothing = np.zeros((0, count, 3), np.float32), np.zeros((frames, 0), np.float32)
    if level == 0:  # no light: nothing to store
        return Compact(*nothing, np.zeros(0, np.int64), np.zeros((frames, 0, 3), np.float32), np.zeros(frames))
    every_frame = Compact(*nothing, np.arange(count), x.astype(np.float32), np.zeros(frames))
    allowance = (bound * level) ** 2 * 3 * w.sum()
    gram = flat @ flat.T
    eigenvalues, vectors = np.linalg.eigh(gram)
    vectors = vectors[:, np.argsort(eigenvalues, kind="stable")[::-1]]

    def fewest_kept(basis):
        """The elements of largest residual, the fewest that bring every frame within the bound."""
        r = _residuals(flat, basis, w)
        order = np.argsort(-r.sum(axis=0), kind="stable")
        left = np.c_[r.sum(axis=1)[:, None], r.sum(axis=1)[:, None] - np.cumsum(r[:, order], axis=1)]
        fits = np.all(left <= allowance, axis=0)
        return np.sort(order[:int(np.argmax(fits)) if fits.any() else count])

    def refitted(kept, basis):
        """The top images of the elements not kept (light that moves bends the basis of all): a few
        steps of subspace iteration on their Gram matrix from the basis of all, then Rayleigh-Ritz.
        Their Gram matrix is the whole one less the kept elements', applied without forming it.
        Any basis is valid (the bound is checked on what it gives); this one is cheap and close."""
        held = x[:, kept, :].reshape(frames, -1)

        def rest_times(b):
            return gram @ b - held @ (held.T @ b)
        for _ in range(4):
            basis, _r = np.linalg.qr(rest_times(basis))
        values, turn = np.linalg.eigh(basis.T @ rest_times(basis))
        return basis @ turn[:, np.argsort(values, kind="stable")[::-1]]

    best = None
    for k in range(min(max_images, frames) + 1):
        if best is not None and k * (count + frames) >= best[0]:
            break  # the images alone would store more than the best so far, and more with every k
        basis = vectors[:, :k]
        kept = fewest_kept(basis)
        if 0 < len(kept) < count and k > 0:  # fit the images to the other elements, choose again
            basis = refitted(kept, basis)
            kept = fewest_kept(basis)
        stored = k * count + frames * k + frames * len(kept)
        if best is None or stored < best[0]:
            best = (stored, basis, kept)
    _stored, basis, kept = best
    images = (basis.T @ flat).reshape(basis.shape[1], count, 3).astype(np.float32)
    compact = Compact(images, basis.astype(np.float32), kept, x[:, kept, :].astype(np.float32), np.zeros(frames))
    errors = _errors(x, compact, w, level)
    if np.any(errors > bound):  # float32 rounding took a frame past the bound: every frame its own
        return every_frame
    return compact._replace(errors=errors)


def _residuals(flat, basis, weight):
    """(F, N): each frame's and element's weighted squared residual off the basis, flat (F, 3N) the
    elements' light, a block of elements at a time so that no temporary holds every frame of every
    element."""
    frames, count = flat.shape[0], flat.shape[1] // 3
    r = np.empty((frames, count))
    for first in range(0, count, _RESIDUAL_BLOCK):
        block = flat[:, 3 * first:3 * (first + _RESIDUAL_BLOCK)]
        residual = (block - basis @ (basis.T @ block)).reshape(frames, -1, 3)
        r[:, first:first + _RESIDUAL_BLOCK] = np.einsum("fnc,fnc,n->fn", residual, residual,
                                                        weight[first:first + _RESIDUAL_BLOCK])
    return r


def reconstruct(compact: Compact, frame_index: int) -> np.ndarray:
    """(N, 3) float32: the elements' light in one frame, summed as the display sums it."""
    shown = np.zeros(compact.images.shape[1:], dtype=np.float32)
    for k in range(compact.images.shape[0]):
        shown += compact.weights[frame_index, k] * compact.images[k]
    shown[compact.kept] = compact.kept_values[frame_index]
    return shown
