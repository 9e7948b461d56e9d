"""How far Cycles' Principled BSDF is from the Lambertian surface the bake reads it as, in this
Blender (runs inside Blender; uses tools/cycles_bake.py): Cycles bakes the corners of the file's
Room, ShortBox and TallBox with its Principled BSDFs as authored, under three sets of light paths,
and with their specular layer off, each against the same bake with the Principled BSDFs rewired
to a Lambertian Diffuse BSDF; printed as the change of the mean over the interior corners
(docs/ACCURACY.md, Limits).

    blender -b blend_fixtures/cornell.blend -P bench/principled.py -- [--samples 128]
"""
import argparse
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import cycles_bake  # noqa: E402

OBJECTS = ("Room", "ShortBox", "TallBox")
INTERIOR_MARGIN = 0.05  # as tests/blender/test_cycles_crosscheck.py
GLOSSY = {"cycles.glossy_bounces": cycles_bake.DEFAULT_BOUNCES}
CAUSTICS = {"cycles.caustics_reflective": True, "cycles.caustics_refractive": True}
VARIANTS = (  # name, settings over cycles_bake.bake_settings, specular layer off
    ("glossy bounces 0, caustics off (tools/cycles_bake.py)", {}, False),
    ("glossy bounces %d, caustics off" % cycles_bake.DEFAULT_BOUNCES, GLOSSY, False),
    ("glossy bounces %d, caustics on (a user's Cycles)" % cycles_bake.DEFAULT_BOUNCES, {**GLOSSY, **CAUSTICS}, False),
    ("Specular 0, glossy bounces %d, caustics on" % cycles_bake.DEFAULT_BOUNCES, {**GLOSSY, **CAUSTICS}, True),
)


def specular_inputs():
    """Every Principled BSDF's specular level input (Specular IOR Level since 4.0, Specular before)."""
    for material in bpy.data.materials:
        for node in material.node_tree.nodes if material.node_tree else ():
            if node.bl_idname == "ShaderNodeBsdfPrincipled":
                yield node.inputs.get("Specular IOR Level") or node.inputs["Specular"]


def interior_mean(values, interior):
    return float(sum(values[name][0][interior[name]].sum() for name in OBJECTS) /
                 sum(values[name][0][interior[name]].size for name in OBJECTS))


def main():
    parser = argparse.ArgumentParser(prog="principled.py")
    parser.add_argument("--samples", type=int, default=128)
    args = parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
    interior = cycles_bake.interior_corners(OBJECTS, INTERIOR_MARGIN)
    lambertian = interior_mean(cycles_bake.bake_corners(OBJECTS, [1], args.samples), interior)
    print("Blender %s, %d samples; Principled BSDFs rewired to Lambertian: mean %.5f"
          % (bpy.app.version_string, args.samples, lambertian))
    for name, settings, no_specular in VARIANTS:
        inputs = list(specular_inputs()) if no_specular else []
        saved = [socket.default_value for socket in inputs]
        for socket in inputs:
            socket.default_value = 0.0
        try:
            mean = interior_mean(cycles_bake.bake_corners(OBJECTS, [1], args.samples, lambertian=False,
                                                          settings=settings), interior)
        finally:
            for socket, value in zip(inputs, saved):
                socket.default_value = value
        print("as authored, %s: mean %.5f, %+.1f %%" % (name, mean, 100.0 * (mean / lambertian - 1.0)))


main()
