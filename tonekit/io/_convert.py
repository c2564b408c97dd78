"""Conversions at the file boundary: float [0, 1] <-> integer pixels, sRGB <-> linear."""

from __future__ import annotations

import numpy as np

from tonekit.errors import ImageIOError
from tonekit.generators.color import linear_to_srgb, srgb_to_linear

_INT_MAX = {8: 255.0, 16: 65535.0}


def to_uint(image: np.ndarray, bits: int) -> np.ndarray:
    """Round and clip float [0, 1] data to 8- or 16-bit integers (never a bare astype).

    ``rint(x * scale)`` computed in float64. float32 input is computed in float32, which
    is the same except where the float32 product rounds onto a half-integer (its rint
    may then go the other way): those few values are redone in float64.
    """
    scale = _INT_MAX[bits]
    dtype = np.uint8 if bits == 8 else np.uint16
    a = np.asarray(image)
    if a.dtype != np.float32:
        return np.clip(np.rint(np.asarray(a, dtype=np.float64) * scale), 0, scale).astype(dtype)
    # A half-integer k + 0.5 (k < 2**16) is a float32, so rounding x * scale to float32
    # never steps over one: it can only land on it. Elsewhere the rint agrees.
    product = a * np.float32(scale)
    out = np.rint(product)
    with np.errstate(invalid="ignore"):  # inf - inf: not a tie
        product -= out
    np.abs(product, out=product)
    ties = np.flatnonzero(product == 0.5)
    if ties.size:
        flat = out.reshape(-1)
        flat[ties] = np.rint(a.reshape(-1)[ties].astype(np.float64) * scale)
    np.clip(out, 0, scale, out=out)
    return out.astype(dtype)


def colour_channels(nchannels: int) -> int:
    """How many leading channels carry colour (the rest is alpha): G, GA, RGB, RGBA."""
    return {1: 1, 2: 1, 3: 3, 4: 3}.get(nchannels, nchannels)


def convert_colour(image: np.ndarray, *, src: str, dst: str) -> np.ndarray:
    """Convert the colour channels of ``image`` between 'srgb' and 'linear'; alpha untouched."""
    if src == dst:
        return image
    out = np.array(image, dtype=np.float32, copy=True)
    n = colour_channels(out.shape[-1])
    fn = srgb_to_linear if (src, dst) == ("srgb", "linear") else linear_to_srgb
    out[..., :n] = fn(out[..., :n])
    return out


def check_image_array(image, name: str = "image") -> np.ndarray:
    """Validate an (H, W) or (H, W, C) float image for writing; returns (H, W, C) float32."""
    arr = np.asarray(image)
    if arr.ndim == 2:
        arr = arr[..., None]
    if arr.ndim != 3 or arr.shape[-1] < 1 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ImageIOError(f"{name}: expected an (H, W) or (H, W, C) array, got shape {arr.shape}")
    if np.issubdtype(arr.dtype, np.integer):
        raise ImageIOError(
            f"{name}: expected float data in [0, 1], got integer dtype {arr.dtype} "
            "(divide by 255 or 65535 first)"
        )
    arr = arr.astype(np.float32, copy=False)
    if not np.all(np.isfinite(arr)):
        raise ImageIOError(f"{name}: contains NaN or infinite values")
    return arr
