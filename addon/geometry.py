"""Pure geometry helpers (numpy only) shared by the mesh and light export."""
import math

import numpy as np

# Disk and ellipse area lights become a fan of this many triangles.
AREA_LIGHT_SEGMENTS = 32


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Applies a 4x4 affine matrix to (N, 3) points."""
    return (points @ matrix[:3, :3].T + matrix[:3, 3]).astype(np.float32)


def transform_normals(matrix: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Transforms (N, 3) normals by the inverse transpose of matrix and renormalises them.

    Zero normals stay zero (the library replaces them by the geometric normal and warns)."""
    normal_matrix = np.linalg.inv(matrix[:3, :3]).T
    out = normals @ normal_matrix.T
    length = np.linalg.norm(out, axis=1, keepdims=True)
    np.divide(out, length, out=out, where=length > 0)
    return out.astype(np.float32)


def flips_winding(matrix: np.ndarray) -> bool:
    """A mirroring transform turns counter-clockwise triangles clockwise."""
    return bool(np.linalg.det(matrix[:3, :3]) < 0)


def area_light_outline(shape: str, size_x: float, size_y: float) -> np.ndarray:
    """The outline of a Blender area light in its local XY plane, (N, 3), counter-clockwise seen
    from -Z (the side the light emits to). Round shapes become a polygon of the same area as the
    ellipse, so radiance and power both match Cycles."""
    half_x, half_y = 0.5 * size_x, 0.5 * size_y
    if shape in ('SQUARE', 'RECTANGLE'):
        xy = [(-half_x, -half_y), (-half_x, half_y), (half_x, half_y), (half_x, -half_y)]
    else:
        n = AREA_LIGHT_SEGMENTS
        polygon_to_circle = math.sqrt(math.pi / (0.5 * n * math.sin(2.0 * math.pi / n)))
        angles = -2.0 * math.pi * np.arange(n) / n
        xy = np.stack([np.cos(angles) * half_x, np.sin(angles) * half_y], axis=1) * polygon_to_circle
    xy = np.asarray(xy, dtype=np.float64)
    return np.concatenate([xy, np.zeros((len(xy), 1))], axis=1)


def fan_triangles(vertex_count: int) -> np.ndarray:
    """Triangles (vertex_count - 2, 3) fanning a convex polygon from its first vertex."""
    rest = np.arange(1, vertex_count - 1, dtype=np.uint32)
    return np.stack([np.zeros_like(rest), rest, rest + 1], axis=1)


def polygon_area(points: np.ndarray) -> float:
    """Area of a planar convex polygon given as (N, 3) points in order."""
    edges = np.cross(points[1:-1] - points[0], points[2:] - points[0])
    return float(0.5 * np.linalg.norm(edges.sum(axis=0)))
