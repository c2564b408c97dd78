"""Small helpers every generator uses to honour the texture contract.

Contract (README, "Conventions"): ``(H, W, 4)`` float32 in [0, 1], sRGB colour with
straight alpha; column 0 is unlit (x = 0), the last column fully lit
(x = 1); row 0 is full detail (D = 1), the last row the coarsest (D = 0).
"""

from __future__ import annotations

import numpy as np


def tone_axis(width: int) -> np.ndarray:
    """Tone value x of each column: 0 at column 0, 1 at the last column."""
    if width == 1:
        return np.ones(1, dtype=np.float32)
    return np.linspace(0.0, 1.0, width, dtype=np.float32)


def detail_axis(height: int) -> np.ndarray:
    """Detail value D of each row: 1 at row 0, 0 at the last row."""
    if height == 1:
        return np.ones(1, dtype=np.float32)
    return np.linspace(1.0, 0.0, height, dtype=np.float32)


def tone_detail_grid(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """``(x, D)`` broadcast to ``shape``: x varies along columns, D along rows."""
    h, w = shape
    x = np.broadcast_to(tone_axis(w)[None, :], (h, w))
    d = np.broadcast_to(detail_axis(h)[:, None], (h, w))
    return x, d


def assemble(rgb, alpha=1.0, *, shape: tuple[int, int] | None = None) -> np.ndarray:
    """Stack colour and alpha into a clipped ``(H, W, 4)`` float32 texture.

    ``rgb`` may be ``(H, W)`` (grey), ``(H, W, 3)`` or a broadcastable colour;
    ``alpha`` a scalar or ``(H, W)``. ``shape`` is needed when neither has one.
    """
    rgb = np.asarray(rgb, dtype=np.float32)
    alpha = np.asarray(alpha, dtype=np.float32)
    if shape is None:
        if rgb.ndim >= 2:
            shape = rgb.shape[:2]
        elif alpha.ndim == 2:
            shape = alpha.shape
        else:
            raise ValueError("assemble: give shape when rgb and alpha are scalars")
    h, w = shape
    if rgb.ndim == 2:
        rgb = rgb[..., None]
    out = np.empty((h, w, 4), dtype=np.float32)
    out[..., :3] = np.broadcast_to(rgb, (h, w, 3)) if rgb.ndim == 3 else rgb
    out[..., 3] = np.broadcast_to(alpha, (h, w))
    np.clip(out, 0.0, 1.0, out=out)
    return out
