"""Prints a digest of every baked attribute (names starting "radiosity") of every mesh of the open
file, so two bakes can be compared bitwise: {mesh: {attribute: sha256 of its float32 values}}.
Arguments: none."""

import hashlib
import os
import sys

import numpy as np

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

digests = {}
for mesh in bpy.data.meshes:
    for attribute in mesh.attributes:
        if not attribute.name.startswith("radiosity") or attribute.data_type not in {"FLOAT_COLOR", "FLOAT"}:
            continue
        field = "color" if attribute.data_type == "FLOAT_COLOR" else "value"
        values = np.zeros(len(attribute.data) * (4 if field == "color" else 1), dtype=np.float32)
        attribute.data.foreach_get(field, values)
        digests.setdefault(mesh.name, {})[attribute.name] = hashlib.sha256(values.tobytes()).hexdigest()
util.emit({"digests": digests})
