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


def window_sums(integral: np.ndarray, rows, cols, half_lo: int, half_hi: int, shape):
    """Sums over [r - half_lo, r + half_hi] x [c - half_lo, c + half_hi], clipped to ``shape``.

    ``integral`` is a cv2 integral image ((H + 1, W + 1), contiguous).
    """
    h, w = shape
    stride = integral.shape[1]
    r0 = np.clip(rows - half_lo, 0, h) * stride
    r1 = np.clip(rows + half_hi + 1, 0, h) * stride
    c0 = np.clip(cols - half_lo, 0, w)
    c1 = np.clip(cols + half_hi + 1, 0, w)
    flat = integral.ravel()  # a view: flat take is several times faster than 2-D indexing
    return flat[r1 + c1] - flat[r0 + c1] - flat[r1 + c0] + flat[r0 + c0]


def masked_box_at(maps: dict, m: np.ndarray, rows, cols, window: int) -> dict:
    """:func:`masked_box` of each array in ``maps``, evaluated only at pixels (rows, cols).

    From integral images (one per map, and one of the mask shared by all),
    so the cost is a few passes over the frame, not a filter per map.
    """
    m8 = np.ascontiguousarray(m).view(np.uint8)
    lo, hi = window // 2, (window - 1) // 2  # cv2.boxFilter's centred anchor
    count = window_sums(cv2.integral(m8), rows, cols, lo, hi, m.shape).astype(np.float64)
    out = {}
    for name, a in maps.items():
        if a.dtype == bool:  # a boolean map: count its pixels inside the mask
            inside = cv2.bitwise_and(np.ascontiguousarray(a).view(np.uint8), m8)
            s = cv2.integral(inside)
        else:
            inside = cv2.multiply(np.ascontiguousarray(a, np.float32), m.astype(np.float32))
            s = cv2.integral(inside, sdepth=cv2.CV_64F)
        out[name] = window_sums(s, rows, cols, lo, hi, m.shape) / count
    return out
