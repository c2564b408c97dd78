"""Private 1D-ramp helpers shared by the gradient, X-Toon, effect and compose generators.

Everything here works on plain arrays; colours are sRGB-encoded unless a
name says ``lin``. Averaging and blending of colours go through linear light
(README, "Conventions"), interpolation *along a ramp* stays in sRGB, which is what
artists expect from a colour ramp editor.
"""

from __future__ import annotations

import numpy as np

from .color import linear_to_srgb, luminance, srgb_to_linear

#: Named multi-stop palettes, dark to light, sRGB. Used by ``gradient`` and ``colorize``.
PALETTES: dict[str, tuple[tuple[float, float, float], ...]] = {
    "grey": ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
    "warm": ((0.16, 0.05, 0.04), (0.62, 0.20, 0.10), (0.96, 0.62, 0.30), (1.0, 0.95, 0.82)),
    "cool": ((0.03, 0.05, 0.16), (0.12, 0.27, 0.55), (0.45, 0.72, 0.90), (0.92, 0.97, 1.0)),
    "sepia": ((0.10, 0.07, 0.04), (0.44, 0.33, 0.22), (0.80, 0.68, 0.50), (0.98, 0.94, 0.84)),
    "fire": ((0.0, 0.0, 0.0), (0.55, 0.04, 0.0), (0.95, 0.45, 0.02), (1.0, 0.92, 0.40)),
    "ice": ((0.02, 0.06, 0.12), (0.20, 0.42, 0.60), (0.70, 0.88, 0.95), (1.0, 1.0, 1.0)),
    "toon": ((0.18, 0.14, 0.30), (0.50, 0.36, 0.55), (0.93, 0.70, 0.58), (1.0, 0.96, 0.88)),
}

PALETTE_NAMES: tuple[str, ...] = tuple(PALETTES)


def smoothstep(edge0, edge1, x) -> np.ndarray:
    """Hermite step from 0 at ``edge0`` to 1 at ``edge1``; a hard step when they coincide."""
    x = np.asarray(x, dtype=np.float32)
    edge0 = np.asarray(edge0, dtype=np.float32)
    edge1 = np.asarray(edge1, dtype=np.float32)
    width = edge1 - edge0
    hard = np.abs(width) < 1e-12
    # Avoid 0/0 where the step is hard; those entries are replaced below.
    t = np.clip((x - edge0) / np.where(hard, 1.0, width), 0.0, 1.0)
    soft = t * t * (3.0 - 2.0 * t)
    return np.where(hard, (x >= edge0).astype(np.float32), soft).astype(np.float32)


def cel_levels(x, levels: int, softness: float) -> np.ndarray:
    """Cel ramp value in [0, 1] for tone ``x``: ``levels`` equal-width bands.

    Band ``k`` covers ``[k/levels, (k+1)/levels)`` and has value ``k/(levels-1)``
    (the lit end belongs to the top band). ``softness`` in [0, 1] is the width
    of each transition as a fraction of a band: 0 gives hard edges (exactly
    ``levels`` distinct values), 1 a continuous staircase.
    """
    x = np.asarray(x, dtype=np.float32)
    if levels <= 1:
        return np.full(x.shape, 0.5, dtype=np.float32)
    half = 0.5 * softness / levels
    t = np.zeros(x.shape, dtype=np.float32)
    for k in range(1, levels):
        b = k / levels
        t += smoothstep(b - half, b + half, x)
    return t / (levels - 1)


def mix(a, b, t) -> np.ndarray:
    """``a + (b - a) * t`` with broadcasting; ``t`` gets a trailing channel axis."""
    a = np.asarray(a, dtype=np.float32)
    b = np.asarray(b, dtype=np.float32)
    t = np.asarray(t, dtype=np.float32)[..., None]
    return a + (b - a) * t


def palette_ramp(t, colors) -> np.ndarray:
    """Evaluate evenly spaced colour stops (sRGB, piecewise linear) at ``t`` in [0, 1]."""
    colors = np.asarray(colors, dtype=np.float32)
    t = np.clip(np.asarray(t, dtype=np.float32), 0.0, 1.0)
    n = len(colors)
    if n == 1:
        return np.broadcast_to(colors[0], (*t.shape, colors.shape[1])).astype(np.float32)
    pos = t * (n - 1)
    i = np.minimum(pos.astype(np.int64), n - 2)
    f = (pos - i)[..., None]
    return (colors[i] * (1.0 - f) + colors[i + 1] * f).astype(np.float32)


def tone_ramp(x, shadow, light, *, levels: int = 0, softness: float = 0.0) -> np.ndarray:
    """Colour of the basic diffuse ramp: smooth (``levels == 0``) or cel bands, shadow to light."""
    t = np.asarray(x, dtype=np.float32) if levels == 0 else cel_levels(x, levels, softness)
    return mix(shadow, light, t)


def saturation(rgb) -> np.ndarray:
    """HSV saturation ``(max - min) / max`` of ``(..., 3)`` colours (0 for black)."""
    rgb = np.asarray(rgb, dtype=np.float32)[..., :3]
    mx = rgb.max(axis=-1)
    mn = rgb.min(axis=-1)
    return np.where(mx > 1e-6, (mx - mn) / np.maximum(mx, 1e-6), 0.0).astype(np.float32)


def desaturate(rgb, amount) -> np.ndarray:
    """Move sRGB colours toward their grey of equal luminance by ``amount`` in [0, 1]."""
    rgb = np.asarray(rgb, dtype=np.float32)
    grey = linear_to_srgb(luminance(rgb))[..., None]
    amount = np.asarray(amount, dtype=np.float32)[..., None]
    return rgb + (grey - rgb) * amount


def mean_color(rgb, axis=None) -> np.ndarray:
    """Mean of sRGB colours taken in linear light, returned sRGB."""
    return linear_to_srgb(srgb_to_linear(rgb).mean(axis=axis))


def texture_from_rows(rows, height: int) -> np.ndarray:
    """Stack a ``(W, C)`` ramp into ``height`` identical rows."""
    rows = np.asarray(rows, dtype=np.float32)
    return np.broadcast_to(rows[None], (height, *rows.shape)).copy()
