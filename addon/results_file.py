"""The animrad CLI's results file (docs/scene-format.md, "Results file"): per mesh and frame the
outgoing radiance and the incoming light of every corner. Read by bake.py --import-results, which
writes a solve done elsewhere (a cluster's `mpirun ... animrad --results`) into the .blend, and by
the benchmarks. Pure data: no bpy."""
import struct

import numpy as np

MAGIC = b"ANIMRES\0"
VERSION = 2


class ResultsFileError(ValueError):
    pass


def read(path):
    """-> (frames, radiance, incoming): per mesh, float32 arrays (frames, corners, 3) viewing the
    file's data. ResultsFileError unless the file is a complete results file of this version."""
    with open(path, "rb") as file:
        raw = file.read()
    if len(raw) < 20 or raw[:8] != MAGIC:
        raise ResultsFileError("%s is not an animrad results file" % path)
    version, frames, meshes = struct.unpack_from("<3I", raw, 8)
    if version != VERSION:
        raise ResultsFileError("%s: results version %d, this add-on reads version %d (solve it again with "
                               "the animrad of this release)" % (path, version, VERSION))
    header = 20 + 4 * meshes
    corners = np.frombuffer(raw, "<u4", meshes, 20).astype(np.int64) if len(raw) >= header else None
    if corners is None or len(raw) != header + 2 * 12 * frames * int(corners.sum()):
        raise ResultsFileError("%s: %d bytes, not the size its header gives (truncated?)" % (path, len(raw)))
    data = np.frombuffer(raw, "<f4", offset=header)
    starts = np.concatenate([[0], np.cumsum(corners * 3 * frames)])
    half = int(starts[-1])

    def block(offset):
        return [data[offset + starts[m]:offset + starts[m + 1]].reshape(frames, int(corners[m]), 3)
                for m in range(meshes)]
    return frames, block(0), block(half)
