"""Per-face averages of an image texture (pure data: numpy only).

A face reflects the light it takes with its average reflectance over its area. For a face whose
Base Color is an image texture that is the texture's mean over the face's UV polygon: each
triangle sampled at the centres of the k^2 sub-triangles of a k-fold subdivision in UV (k its
longest edge in pixels, so about two samples a pixel, up to MAX_SPLIT), looked up as Cycles does
(Closest, or bilinear between pixel centres, repeating or clamped at the edges, an sRGB image
decoded after interpolation), the triangles weighted by their area on the surface.
"""
from typing import Tuple

import numpy as np

from .images import srgb_to_linear

MAX_SPLIT = 16


def lookup(rgb: np.ndarray, uv: np.ndarray, closest: bool, repeat: Tuple[bool, bool]) -> np.ndarray:
    """rgb (H, W, 3) as stored, bottom row first, at uv (N, 2): (N, 3), still encoded. repeat: per
    axis (u, v), whether the image repeats beyond [0, 1] or its edge pixels extend."""
    height, width = rgb.shape[:2]
    x, y = uv[:, 0] * width, uv[:, 1] * height

    def column(values):
        return np.mod(values, width) if repeat[0] else np.clip(values, 0, width - 1)

    def row(values):
        return np.mod(values, height) if repeat[1] else np.clip(values, 0, height - 1)

    if closest:
        return rgb[row(np.floor(y).astype(np.int64)), column(np.floor(x).astype(np.int64))]
    x, y = x - 0.5, y - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    columns, rows = (column(x0), column(x0 + 1)), (row(y0), row(y0 + 1))
    top = rgb[rows[0], columns[0]] * (1 - fx) + rgb[rows[0], columns[1]] * fx
    bottom = rgb[rows[1], columns[0]] * (1 - fx) + rgb[rows[1], columns[1]] * fx
    return top * (1 - fy) + bottom * fy


def _pattern(split: int) -> np.ndarray:
    """Barycentric centres of the split^2 sub-triangles of a triangle, (split^2, 3)."""
    points = []
    for a in range(split):
        for b in range(split - a):
            points.append(((a + 1 / 3) / split, (b + 1 / 3) / split))
            if a + b + 1 < split:
                points.append(((a + 2 / 3) / split, (b + 2 / 3) / split))
    wa, wb = np.array(points).T
    return np.stack([wa, wb, 1.0 - wa - wb], axis=1)


def face_averages(rgb: np.ndarray, encoded: bool, closest: bool, repeat: bool, triangle_uv: np.ndarray,
                  triangle_face: np.ndarray, triangle_area: np.ndarray, face_count: int) -> np.ndarray:
    """The texture's linear mean over each face, (face_count, 3) float64 (0 for faces without
    triangles): triangle_uv (T, 3, 2) the UVs of each triangle's corners, triangle_face (T,) its
    face, triangle_area (T,) its area on the surface."""
    height, width = rgb.shape[:2]
    pixels = triangle_uv * np.array([width, height])
    extent = np.max(np.abs(pixels[:, [1, 2, 0]] - pixels), axis=(1, 2))  # longest edge's larger axis, pixels
    split = np.clip(np.ceil(extent), 1, MAX_SPLIT).astype(np.int64)
    sums = np.zeros((face_count, 3))
    weights = np.zeros(face_count)
    stored = rgb.astype(np.float64)
    for k in np.unique(split):
        chosen = np.flatnonzero(split == k)
        pattern = _pattern(int(k))  # (P, 3)
        uv = np.einsum("pc,tcd->tpd", pattern, triangle_uv[chosen]).reshape(-1, 2)
        values = lookup(stored, uv, closest, (repeat, repeat))
        if encoded:
            values = srgb_to_linear(values)
        means = values.reshape(len(chosen), len(pattern), 3).mean(axis=1)
        np.add.at(sums, triangle_face[chosen], means * triangle_area[chosen, None])
        np.add.at(weights, triangle_face[chosen], triangle_area[chosen])
    return np.divide(sums, weights[:, None], out=np.zeros_like(sums), where=weights[:, None] > 0)
