#!/bin/sh
# Rebuilds every fixture .blend in this folder from its generator script (make_<name>.py).
# Usage: blend_fixtures/make_all.sh   (BLENDER overrides the blender executable)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
blender=${BLENDER:-blender}
for script in "$here"/make_*.py; do
    name=$(basename "$script" .py)
    name=${name#make_}
    [ "$name" = hostile ] && continue  # writes a folder of scenes at test time (tests/blender/test_hostile.py)
    echo "fixture: $name.blend"
    "$blender" -b --factory-startup --python-exit-code 1 -P "$script" -- "$here/$name.blend" >/dev/null
done
