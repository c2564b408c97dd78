"""Antialiased stroke and dot rasterisation into a (possibly periodic) pixel domain.

Everything works on *log transmission*: a mark of coverage c lets ``1 - c`` of
the paper through, and overlapping marks multiply, so their logs add. That
makes a batch of marks one ``np.bincount`` and keeps the union of a larger
stroke set pixelwise at least as dark as a smaller one (what nesting needs).

Coordinates are pixels: pixel ``(row i, col j)`` has its centre at
``(j + 0.5, i + 0.5)``; angles are in radians, counter-clockwise as seen on
screen (row 0 at the top), so direction ``theta`` is ``(cos, -sin)``.
"""

from __future__ import annotations

import math

import numpy as np

from ._texture import assemble
from .color import linear_to_srgb, srgb_to_linear

#: Coverage is capped below 1 so its log stays finite; 1e-6 transmission is black.
_MAX_COVERAGE = 1.0 - 1e-6


def _fold(idx: np.ndarray, size: int, wrap: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Wrap pixel indices into ``[0, size)`` or report which ones fall outside."""
    if wrap:
        if idx.size and -size <= idx.min() and idx.max() < 2 * size:
            # At most one period out (the usual case): a shift, not an integer division.
            return idx + size * ((idx < 0).astype(idx.dtype) - (idx >= size)), None
        return np.mod(idx, size), None
    return np.clip(idx, 0, size - 1), (idx >= 0) & (idx < size)


def _scatter(
    shape: tuple[int, int], rows, cols, cov: np.ndarray, wrap: tuple[bool, bool]
) -> np.ndarray:
    """Sum ``log(1 - cov)`` of patches into a flat ``H*W`` array."""
    h, w = shape
    if cov.ndim == 1:
        # Only the marks' pixels (zero coverage adds nothing), in the same order.
        keep = np.flatnonzero(cov)
        rows, cols, cov = rows[keep], cols[keep], cov[keep]
    r, rin = _fold(rows, h, wrap[1])
    c, cin = _fold(cols, w, wrap[0])
    flat = r * w + c
    logt = np.log1p(-np.minimum(cov, _MAX_COVERAGE))
    if rin is not None:
        logt = logt * rin
    if cin is not None:
        logt = logt * cin
    return np.bincount(flat.ravel(), logt.ravel(), minlength=h * w)


def box_overlap(dist: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Coverage of a pixel by a band of ``width`` whose centre line is ``dist`` away.

    The exact overlap of a one-pixel box filter with the band, measured
    across it: it equals ``width`` for thin bands (so a hairline stays grey
    instead of vanishing) and reaches 1 inside wide ones.
    """
    half = 0.5 * width
    return np.clip(np.minimum(dist + 0.5, half) - np.maximum(dist - 0.5, -half), 0.0, 1.0)


def _band_pixels(cx, cy, ux, uy, half, reach, kx, ky):
    """The pixels of each stroke's patch that a stroke can cover, in patch order.

    The patch of stroke i is ``floor(cy_i) + [-ky, ky]`` rows by ``floor(cx_i) +
    [-kx, kx]`` columns; a stroke covers only pixel centres within ``reach`` of its
    segment, inside the rectangle ``|along| <= half + reach``, ``|perp| <= reach``.
    Each patch row crosses that rectangle in one interval of columns (widened by a
    pixel against rounding). Returns, per pixel, stroke-major, then by row, then by
    column (the patch's own order, less pixels of zero coverage): the stroke index,
    the pixel row, the column offset from ``floor(cx)``, and ``qy`` (the row centre
    relative to ``cy``, as the caller would compute it).
    """
    n = len(cx)
    r0 = np.floor(cy)
    c0 = np.floor(cx)
    oy = np.arange(-ky, ky + 1, dtype=np.float64)
    rows = r0[:, None] + oy[None, :]  # (n, patch rows), whole numbers
    # Row centres relative to each stroke's centre: = rows + 0.5 - cy as integers do.
    qy = rows + 0.5 - cy[:, None]
    tiny = 1e-12
    sx = np.where(np.abs(ux) < tiny, np.copysign(tiny, ux), ux)[:, None]
    sy = np.where(np.abs(uy) < tiny, np.copysign(tiny, uy), uy)[:, None]
    a = (half + reach)[:, None]
    r = reach[:, None]
    # |qx ux + qy uy| <= a and |qy ux - qx uy| <= r, each an interval of qx.
    p1, p2 = (-a - qy * sy) / sx, (a - qy * sy) / sx
    p3, p4 = (qy * sx - r) / sy, (qy * sx + r) / sy
    lo = np.maximum(np.minimum(p1, p2), np.minimum(p3, p4))
    hi = np.minimum(np.maximum(p1, p2), np.maximum(p3, p4))
    # Pixel column offsets whose centre qx = c0 + ox + 0.5 - cx lies in [lo, hi].
    shift = (cx - c0 - 0.5)[:, None]
    first = np.clip(np.ceil(lo + shift) - 1, -kx, kx + 1).astype(np.int64).ravel()
    last = np.clip(np.floor(hi + shift) + 1, -kx - 1, kx).astype(np.int64).ravel()
    count = np.maximum(last - first + 1, 0)
    total = int(count.sum())
    # Column offsets: each row's interval first..last, one after the other.
    ox = np.arange(total) + np.repeat(first - (np.cumsum(count) - count), count)
    per_stroke = count.reshape(n, -1).sum(axis=1)
    stroke = np.repeat(np.arange(n), per_stroke)
    return stroke, np.repeat(rows.ravel(), count).astype(np.int64), ox, np.repeat(qy.ravel(), count)


def segments_log_transmission(
    shape: tuple[int, int],
    cx: np.ndarray,
    cy: np.ndarray,
    theta: np.ndarray,
    length: np.ndarray,
    width: np.ndarray,
    *,
    taper: float = 0.0,
    row_scale: np.ndarray | None = None,
    wrap: tuple[bool, bool] = (True, True),
) -> np.ndarray:
    """Rasterise round-capped segments; return ``sum log(1 - coverage)`` as ``(H, W)``.

    Each stroke is centred at ``(cx, cy)`` with direction ``theta``, total
    ``length`` and ``width`` (arrays of one value per stroke). ``taper`` in
    [0, 1] narrows the ends (width times ``1 - taper * (s/half)^2`` at
    distance ``s`` from the middle), like a pen lifted at both ends.
    ``row_scale`` (one factor per texture row) scales the width row by row;
    the detail axis uses it to thin strokes.

    Only the pixels near each stroke are evaluated (:func:`_band_pixels`: a thin
    band, not the stroke's bounding square, which is mostly empty for a long thin
    slanted stroke); a pixel of zero coverage adds nothing, and the others are
    summed in the same order, so the result is the same as over whole patches.
    """
    h, w = shape
    n = len(cx)
    if n == 0:
        return np.zeros((h, w))
    ux, uy = np.cos(theta), -np.sin(theta)
    half = 0.5 * length
    kx = math.ceil(float(np.max(np.abs(ux) * half + 0.5 * width + 1.0)))
    ky = math.ceil(float(np.max(np.abs(uy) * half + 0.5 * width + 1.0)))
    # Coverage needs dist < wid / 2 + 0.5, and wid <= width * max(row_scale, 1).
    scale = 1.0 if row_scale is None else max(1.0, float(np.max(row_scale)))
    reach = 0.5 * np.asarray(width, dtype=np.float64) * scale + 0.5
    k, rows, ox, qy = _band_pixels(cx, cy, ux, uy, half, reach, kx, ky)
    cols = np.floor(cx).astype(np.int64)[k] + ox
    qx = cols + 0.5 - cx[k]
    u_x, u_y = ux[k], uy[k]
    along = qx * u_x + qy * u_y
    perp = qy * u_x - qx * u_y
    hl = half[k]
    excess = np.maximum(np.abs(along) - hl, 0.0)
    dist = np.sqrt(perp * perp + excess * excess)
    wid = width[k] * (1.0 - taper * np.minimum(np.abs(along) / hl, 1.0) ** 2)
    if row_scale is not None:
        rr = np.mod(rows, h) if wrap[1] else np.clip(rows, 0, h - 1)
        wid = wid * np.asarray(row_scale, dtype=np.float64)[rr]
    cov = box_overlap(dist, wid)
    return _scatter(shape, rows, cols, cov, wrap).reshape(h, w)


def discs_log_transmission(
    shape: tuple[int, int],
    cx: np.ndarray,
    cy: np.ndarray,
    radius: float,
    *,
    row_scale: np.ndarray | None = None,
    opacity: np.ndarray | None = None,
    wrap: tuple[bool, bool] = (True, True),
) -> np.ndarray:
    """Rasterise antialiased discs; return ``sum log(1 - coverage)`` as ``(H, W)``.

    Edge coverage is the box-filter ramp ``clip(r + 0.5 - d, 0, 1)``. Discs
    smaller than one pixel in radius are drawn at radius 1 and dimmed by the
    area ratio, so a shrinking dot fades out smoothly instead of aliasing.
    ``row_scale`` (one factor per texture row) scales the radius at each
    pixel by that pixel's row, so a dot drawn across a wrapped edge takes the
    size of the rows it lands on; ``opacity`` scales each dot.
    """
    h, w = shape
    n = len(cx)
    if n == 0:
        return np.zeros((h, w))
    k = math.ceil(radius + 1.0)
    off = np.arange(-k, k + 1)
    c0 = np.floor(cx).astype(np.int64)
    r0 = np.floor(cy).astype(np.int64)
    cols = c0[:, None, None] + off[None, None, :]
    rows = r0[:, None, None] + off[None, :, None]
    dist = np.hypot(cols + 0.5 - cx[:, None, None], rows + 0.5 - cy[:, None, None])
    rad = np.full((n, 1, 1), float(radius))
    if row_scale is not None:
        rr = np.mod(rows, h) if wrap[1] else np.clip(rows, 0, h - 1)
        rad = rad * np.asarray(row_scale, dtype=np.float64)[rr]
    drawn = np.maximum(rad, 1.0)
    gain = (rad / drawn) ** 2
    if opacity is not None:
        gain = gain * np.asarray(opacity, dtype=np.float64)[:, None, None]
    cov = np.clip(drawn + 0.5 - dist, 0.0, 1.0) * gain
    rows_b, cols_b = np.broadcast_arrays(rows, cols)
    return _scatter(shape, rows_b, cols_b, cov, wrap).reshape(h, w)


def sample_periodic(
    image: np.ndarray, x: np.ndarray, y: np.ndarray, wrap: tuple[bool, bool]
) -> np.ndarray:
    """Nearest-pixel lookup of ``image`` at points (wrapped or clamped per axis)."""
    h, w = image.shape
    c = np.floor(x).astype(np.int64)
    r = np.floor(y).astype(np.int64)
    c = np.mod(c, w) if wrap[0] else np.clip(c, 0, w - 1)
    r = np.mod(r, h) if wrap[1] else np.clip(r, 0, h - 1)
    return image[r, c]


def shade_coverage(cov: np.ndarray, ink, paper, paper_alpha: float, alpha_rows=None) -> np.ndarray:
    """Mix ``ink`` over ``paper`` by coverage in linear light; straight-alpha texture.

    Linear-light mixing makes luminance affine in coverage, so a column whose
    mean coverage is lower is never darker. Alpha is
    ``paper_alpha + (1 - paper_alpha) * cov``, times ``alpha_rows`` per row if given.
    """
    ink_l = srgb_to_linear(np.asarray(ink, dtype=np.float64)).astype(np.float64)
    paper_l = srgb_to_linear(np.asarray(paper, dtype=np.float64)).astype(np.float64)
    rgb = linear_to_srgb(paper_l + (ink_l - paper_l) * cov[..., None])
    alpha = paper_alpha + (1.0 - paper_alpha) * cov
    if alpha_rows is not None:
        alpha = alpha * np.asarray(alpha_rows)[:, None]
    return assemble(rgb, alpha)
