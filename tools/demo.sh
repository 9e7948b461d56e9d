#!/bin/sh
# The main job: bake the door fixture (an office and a living room, a door opening over 40 frames,
# a TV changing color every frame) headless, then render a contact sheet of five frames from the
# baked file with the add-on not loaded. Run after tools/setup.sh. Writes build/demo/.
# The bake is a preview: 500 shots (every emitter and the brightest walls) with the ambient term
# standing in for the light not yet shot; progressive refinement on 20,000 small faces needs far
# more shots to converge.
set -eu
cd "$(dirname "$0")/.."
mkdir -p build/demo
blender -b --factory-startup --python-exit-code 1 blend_fixtures/door.blend -P bake.py -- \
  --output build/demo/door_baked.blend --stats build/demo/door_stats.json --max-shots 500 --samples 8 --ambient
blender -b --factory-startup --python-exit-code 1 build/demo/door_baked.blend -P tools/contact_sheet.py -- \
  --frames 1,10,20,30,40 --output build/demo/door_contact_sheet.png
echo "baked: build/demo/door_baked.blend"
echo "stats: build/demo/door_stats.json"
echo "contact sheet: build/demo/door_contact_sheet.png"
