"""Animated GIF writing through Pillow.

OpenImageIO reads GIFs (subimages) but its GIF writer drops alpha, and tone
sequences are often transparent, so writing goes through Pillow, which keeps
a 1-bit transparency: pixels with alpha < 0.5 become transparent.
"""

from __future__ import annotations

import numpy as np
from PIL import Image

from ._atomic import atomic_path
from ._convert import convert_colour, to_uint


def write_gif(path, frames: np.ndarray, *, fps: float, colorspace: str = "srgb") -> None:
    """Write ``(F, H, W, C)`` float frames as a looping GIF, atomically."""
    frames = convert_colour(frames, src=colorspace, dst="srgb")
    c = frames.shape[-1]
    rgb = np.repeat(frames[..., :1], 3, axis=-1) if c in (1, 2) else frames[..., :3]
    alpha = frames[..., -1] if c in (2, 4) else np.ones(frames.shape[:3], np.float32)
    rgba = np.concatenate([to_uint(rgb, 8), np.where(alpha >= 0.5, 255, 0)[..., None]], axis=-1)
    images = [Image.fromarray(np.ascontiguousarray(f, dtype=np.uint8), "RGBA") for f in rgba]
    duration = max(int(round(1000.0 / fps)), 10)  # GIF stores centiseconds
    with atomic_path(path) as tmp:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=duration,
            loop=0,
            disposal=2,  # clear each frame so transparent pixels do not show the previous one
            optimize=False,
        )
