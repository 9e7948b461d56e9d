"""Renders frames of a baked file with Cycles and tiles them into one PNG (a contact sheet).

blender -b baked.blend -P tools/contact_sheet.py -- --frames 1,10,20 --output sheet.png
[--width 320] [--height 180] [--samples 4]

Runs without the add-on: the baked file's "Radiosity Display" modifier and the "Radiosity Light"
group in its materials show each frame's own radiosity attribute.
"""
import argparse
import os
import sys
import tempfile

import bpy
import numpy as np


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="contact_sheet.py", description=__doc__.splitlines()[0])
    parser.add_argument("--frames", required=True, help="comma-separated frame numbers")
    parser.add_argument("--output", required=True, help="PNG file to write")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=180)
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--columns", type=int, default=0, help="tiles per row (default: all in one row)")
    return parser.parse_args(argv)


def render_frame(scene, frame, path):
    scene.frame_set(frame)
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    pixels = np.array(image.pixels[:], dtype=np.float32).reshape(image.size[1], image.size[0], 4)
    bpy.data.images.remove(image)
    return pixels


def main():
    args = parse_arguments()
    frames = [int(f) for f in args.frames.split(",")]
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = args.samples
    scene.render.resolution_x = args.width
    scene.render.resolution_y = args.height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.view_settings.view_transform = "Standard"
    tiles = []
    with tempfile.TemporaryDirectory() as folder:
        for frame in frames:
            tiles.append(render_frame(scene, frame, os.path.join(folder, "frame_%04d.png" % frame)))
    columns = args.columns or len(tiles)
    rows = (len(tiles) + columns - 1) // columns
    height, width = tiles[0].shape[:2]
    sheet = np.ones((rows * height, columns * width, 4), dtype=np.float32)
    for i, tile in enumerate(tiles):
        # Blender's pixel rows run bottom-up; the first tile goes top-left.
        row = rows - 1 - i // columns
        sheet[row * height:(row + 1) * height, (i % columns) * width:(i % columns + 1) * width] = tile
    image = bpy.data.images.new("contact_sheet", columns * width, rows * height, alpha=True)
    image.pixels[:] = sheet.ravel()
    image.filepath_raw = os.path.abspath(args.output)
    image.file_format = "PNG"
    image.save()
    print("contact sheet: %s (frames %s)" % (args.output, ", ".join(map(str, frames))))


main()
