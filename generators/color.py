"""Colour helpers: the sRGB transfer curve and luminance.

Tone textures store sRGB-encoded colour (README, "Conventions"); arithmetic that should
happen in linear light (blending, averaging) converts first.
"""

from __future__ import annotations

import numpy as np


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB decoding; input and output in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float32), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB encoding; input and output in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float32), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055).astype(np.float32)


#: Rec. 709 luma weights, applied to linear RGB to get relative luminance.
LUMA_709 = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)


def luminance(rgb: np.ndarray, *, srgb: bool = True) -> np.ndarray:
    """Relative luminance (linear, [0, 1]) of an ``(..., 3+)`` colour array."""
    rgb = np.asarray(rgb, dtype=np.float32)[..., :3]
    if srgb:
        rgb = srgb_to_linear(rgb)
    return rgb @ LUMA_709
