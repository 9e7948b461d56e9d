"""A fixture at other settings, for the benchmarks: its own generator with top-level constants
replaced, so the variant is the same scene.

    blender -b --factory-startup -P bench/make_variant.py -- door STEP=0.05 FRAMES=100 OUT.blend
    blender -b --factory-startup -P bench/make_variant.py -- sky_room ROOM_STEP=0.125 OUT.blend

Runs blend_fixtures/make_NAME.py with each `CONSTANT = ...` line given replaced by the value (a
Python literal). The door: STEP its grid spacing (0.1 m: about 20,000 faces; halving it quadruples
the faces), FRAMES its frame count (40; the door always swings 0 to 90 degrees over all frames and
the TV changes color every frame). The window rooms (sky_room, sun_room): ROOM_STEP the room's face
size (0.25 m), GROUND_STEP the ground's (1 m).
"""
import ast
import os
import re
import sys

FIXTURES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "blend_fixtures")


def substitute(source, generator, name, value):
    """Replaces the generator's top-level `NAME = ...` line; fails loudly if the line is gone."""
    pattern = re.compile(r"^%s = .*$" % re.escape(name), re.MULTILINE)
    if len(pattern.findall(source)) != 1:
        raise SystemExit("error: %s has no single top-level '%s = ' line" % (generator, name))
    return pattern.sub("%s = %r" % (name, value), source)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) < 2 or any("=" not in setting for setting in argv[1:-1]):
        raise SystemExit("usage: blender -b --factory-startup -P bench/make_variant.py -- "
                         "FIXTURE [CONSTANT=VALUE ...] OUT.blend")
    generator = os.path.join(FIXTURES, "make_%s.py" % argv[0])
    with open(generator, encoding="utf-8") as file:
        source = file.read()
    for setting in argv[1:-1]:
        name, _, value = setting.partition("=")
        source = substitute(source, generator, name, ast.literal_eval(value))
    sys.argv = [sys.argv[0], "--", argv[-1]]  # the generator's output_path() reads this
    exec(compile(source, generator, "exec"), {"__file__": generator, "__name__": "__main__"})


main()
