"""The door fixture at another resolution or frame count, for the scaling and extra-frame benchmarks:

    blender -b --factory-startup -P bench/make_door_variant.py -- --step 0.05 --frames 100 OUT.blend

Runs blend_fixtures/make_door.py with its grid spacing STEP (0.1 m: about 20,000 faces; halving it
quadruples the faces) and its frame count FRAMES (40; the door always swings 0 to 90 degrees over
all frames and the TV changes color every frame) replaced, so the variant is the same scene.
"""
import argparse
import os
import re
import sys

GENERATOR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "blend_fixtures", "make_door.py")


def substitute(source, name, value):
    """Replaces the generator's top-level `NAME = ...` line; fails loudly if the line is gone."""
    pattern = re.compile(r"^%s = .*$" % name, re.MULTILINE)
    if len(pattern.findall(source)) != 1:
        raise SystemExit("error: %s has no single top-level '%s = ' line" % (GENERATOR, name))
    return pattern.sub("%s = %r" % (name, value), source)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="make_door_variant.py")
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("output")
    arguments = parser.parse_args(argv)
    with open(GENERATOR, encoding="utf-8") as file:
        source = file.read()
    source = substitute(substitute(source, "STEP", arguments.step), "FRAMES", arguments.frames)
    sys.argv = [sys.argv[0], "--", arguments.output]  # the generator's output_path() reads this
    exec(compile(source, GENERATOR, "exec"), {"__file__": GENERATOR, "__name__": "__main__"})


main()
