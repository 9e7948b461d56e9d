"""Compares two animrad results files (docs/scene-format.md) of the same scene solved by two builds.

usage: python3 compare_results.py A.bin B.bin [--tolerance T]

Same frames, meshes and corners, and every radiance within T (relative to the largest radiance of
A) of the other's. Prints the largest difference; exits 1 when they differ, 2 on unreadable files.
"""
import argparse
import struct
import sys

import numpy as np

MAGIC = b"ANIMRES\0"


def read_results(path):
    """(frame count, corner counts, all radiance floats in file order)."""
    data = open(path, "rb").read()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not an animrad results file")
    version, frames, meshes = struct.unpack_from("<3I", data, 8)
    if version != 1:
        raise ValueError(f"{path}: results version {version}, expected 1")
    corners = struct.unpack_from(f"<{meshes}I", data, 20)
    values = np.frombuffer(data, dtype="<f4", offset=20 + 4 * meshes)
    if values.size != 3 * frames * sum(corners):
        raise ValueError(f"{path}: {values.size} floats, expected {3 * frames * sum(corners)}")
    return frames, corners, values


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first")
    parser.add_argument("second")
    parser.add_argument("--tolerance", type=float, default=1e-4)
    options = parser.parse_args()
    try:
        frames_a, corners_a, a = read_results(options.first)
        frames_b, corners_b, b = read_results(options.second)
    except (OSError, ValueError, struct.error) as error:
        print(f"compare_results: {error}", file=sys.stderr)
        return 2
    if (frames_a, corners_a) != (frames_b, corners_b):
        print(f"compare_results: different shapes: {frames_a} frames {corners_a} corners "
              f"vs {frames_b} frames {corners_b} corners")
        return 1
    scale = float(np.abs(a).max()) or 1.0
    difference = np.abs(a.astype(np.float64) - b) / scale
    worst = int(np.argmax(difference))
    print(f"compare_results: {a.size} values, largest difference {difference[worst]:.3g} of the largest "
          f"radiance {scale:.4g} (value {worst}: {a[worst]:.6g} vs {b[worst]:.6g}), "
          f"{int(np.count_nonzero(difference > options.tolerance))} above {options.tolerance:g}")
    return 0 if difference[worst] <= options.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
