"""Filters restricted to a mask (normalised convolution): the background never leaks in.

A Gaussian or box average over the masked pixels only is
``blur(a * m) / blur(m)``; outside the mask the result is 0.
"""

from __future__ import annotations

import cv2
import numpy as np


def _ratio(num: np.ndarray, den: np.ndarray, mf: np.ndarray) -> np.ndarray:
    # Inside the mask den >= the pixel's own weight; the floor only keeps the
    # far outside finite before the mask zeroes it. (cv2 element-wise ops:
    # several times faster than NumPy's masked divide.)
    return cv2.multiply(cv2.divide(num, cv2.max(den, 1e-6)), mf)


def masked_gaussian(a: np.ndarray, m: np.ndarray | None, sigma: float) -> np.ndarray:
    """Gaussian average of ``a`` over the pixels of ``m`` (all pixels if None)."""
    if m is None:
        return cv2.GaussianBlur(a, (0, 0), sigma, borderType=cv2.BORDER_REFLECT)
    mf = m.astype(np.float32)
    num = cv2.GaussianBlur(cv2.multiply(a, mf), (0, 0), sigma, borderType=cv2.BORDER_CONSTANT)
    den = cv2.GaussianBlur(mf, (0, 0), sigma, borderType=cv2.BORDER_CONSTANT)
    return _ratio(num, den, mf)


def masked_box(a: np.ndarray, m: np.ndarray | None, window: int) -> np.ndarray:
    """Mean of ``a`` in a ``window`` box over the pixels of ``m`` (all pixels if None)."""
    k = (window, window)
    if m is None:
        return cv2.boxFilter(a, -1, k, borderType=cv2.BORDER_REFLECT)
    mf = m.astype(np.float32)
    num = cv2.boxFilter(cv2.multiply(a, mf), -1, k, borderType=cv2.BORDER_CONSTANT)
    den = cv2.boxFilter(mf, -1, k, borderType=cv2.BORDER_CONSTANT)
    return _ratio(num, den, mf)


def erode(m: np.ndarray, radius: int) -> np.ndarray:
    """``m`` without a rim of ``radius`` pixels (a (2r+1) square structuring element)."""
    if radius <= 0 or m.all():
        return m
    k = np.ones((2 * radius + 1, 2 * radius + 1), np.uint8)
    u8 = np.ascontiguousarray(m).view(np.uint8)
    return cv2.erode(u8, k, borderType=cv2.BORDER_REPLICATE).view(bool)


def window_index(rows, cols, half_lo: int, half_hi: int, shape) -> tuple:
    """Flat indices into an integral image of ``shape`` + 1 for :func:`sums_at`.

    The windows are [r - half_lo, r + half_hi] x [c - half_lo, c + half_hi],
    clipped to ``shape``; computed once, they serve every integral image of
    that shape.
    """
    h, w = shape
    stride = w + 1
    r0 = np.clip(rows - half_lo, 0, h) * stride
    r1 = np.clip(rows + half_hi + 1, 0, h) * stride
    c0 = np.clip(cols - half_lo, 0, w)
    c1 = np.clip(cols + half_hi + 1, 0, w)
    return r1 + c1, r0 + c1, r1 + c0, r0 + c0


def sums_at(integral: np.ndarray, index: tuple) -> np.ndarray:
    """Window sums from a cv2 integral image ((H + 1, W + 1), contiguous).

    ``index`` from :func:`window_index`.
    """
    flat = integral.ravel()  # a view: flat take is several times faster than 2-D indexing
    a, b, c, d = index
    return flat[a] - flat[b] - flat[c] + flat[d]


def window_sums(integral: np.ndarray, rows, cols, half_lo: int, half_hi: int, shape):
    """Sums over [r - half_lo, r + half_hi] x [c - half_lo, c + half_hi], clipped to ``shape``.

    ``integral`` is a cv2 integral image ((H + 1, W + 1), contiguous).
    """
    return sums_at(integral, window_index(rows, cols, half_lo, half_hi, shape))


def box_index(rows, cols, window: int, shape) -> tuple:
    """:func:`window_index` of ``window`` boxes placed as cv2.boxFilter's centred anchor."""
    return window_index(rows, cols, window // 2, (window - 1) // 2, shape)


def masked_count_at(m: np.ndarray, index: tuple) -> np.ndarray:
    """Masked pixels in each box of ``index`` (:func:`box_index`), float64."""
    m8 = np.ascontiguousarray(m).view(np.uint8)
    return sums_at(cv2.integral(m8), index).astype(np.float64)


def masked_mean_at(a, m, index: tuple, count, *, masked: bool = False) -> np.ndarray:
    """:func:`masked_box` of ``a`` in each box of ``index``; ``count`` from :func:`masked_count_at`.

    ``masked``: ``a`` is already 0 outside ``m`` (float maps), so it is not masked again.
    """
    if a.dtype == bool:  # a boolean map: count its pixels inside the mask
        m8 = np.ascontiguousarray(m).view(np.uint8)
        inside = cv2.bitwise_and(np.ascontiguousarray(a).view(np.uint8), m8)
        s = cv2.integral(inside)
    else:
        inside = np.ascontiguousarray(a, np.float32)
        if not masked:
            inside = cv2.multiply(inside, m.astype(np.float32))
        s = cv2.integral(inside, sdepth=cv2.CV_64F)
    return sums_at(s, index) / count


def masked_box_at(maps: dict, m: np.ndarray, rows, cols, window: int) -> dict:
    """:func:`masked_box` of each array in ``maps``, evaluated only at pixels (rows, cols).

    From integral images (one per map, and one of the mask shared by all),
    so the cost is a few passes over the frame, not a filter per map.
    """
    index = box_index(rows, cols, window, m.shape)
    count = masked_count_at(m, index)
    return {name: masked_mean_at(a, m, index, count) for name, a in maps.items()}
