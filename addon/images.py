"""Image pixels as Blender stores them (touches bpy), for the image-textured colours and the
world's environment image, and the sRGB decoding that makes them linear."""
from typing import Optional, Tuple

import numpy as np


def srgb_to_linear(values: np.ndarray) -> np.ndarray:
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4)


def stored_rgb(image) -> Optional[Tuple[np.ndarray, bool]]:
    """The image's pixels as Blender keeps them, (height, width, 3) float32 with the bottom row
    first, and whether they are sRGB-encoded (byte images in sRGB: Cycles interpolates those
    encoded and decodes after); None when the image has no pixels (its file is missing)."""
    count = len(image.pixels)  # loads the image; 0 when its file is missing
    if count == 0 or image.channels == 0:
        return None
    pixels = np.empty(count, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    width, height = image.size
    pixels = pixels.reshape(height, width, image.channels)
    rgb = pixels[..., :3] if image.channels >= 3 else np.repeat(pixels[..., :1], 3, axis=2)
    encoded = not image.is_float and image.colorspace_settings.name == 'sRGB'
    return np.ascontiguousarray(rgb), encoded


def is_still(image) -> bool:
    """A single image (a file or packed), not a sequence or movie whose pixels change per frame."""
    return image.source in ('FILE', 'GENERATED')
