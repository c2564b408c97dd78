"""Filters restricted to a mask (normalised convolution): the background never leaks in.

A Gaussian or box average over the masked pixels only is
``blur(a * m) / blur(m)``; outside the mask the result is 0.
"""

from __future__ import annotations

import cv2
import numpy as np


def _ratio(num: np.ndarray, den: np.ndarray, m: np.ndarray) -> np.ndarray:
    out = np.zeros_like(num)
    np.divide(num, den, out=out, where=m & (den > 1e-6))
    return out


def masked_gaussian(a: np.ndarray, m: np.ndarray | None, sigma: float) -> np.ndarray:
    """Gaussian average of ``a`` over the pixels of ``m`` (all pixels if None)."""
    if m is None:
        return cv2.GaussianBlur(a, (0, 0), sigma, borderType=cv2.BORDER_REFLECT)
    mf = m.astype(np.float32)
    num = cv2.GaussianBlur(a * mf, (0, 0), sigma, borderType=cv2.BORDER_CONSTANT)
    den = cv2.GaussianBlur(mf, (0, 0), sigma, borderType=cv2.BORDER_CONSTANT)
    return _ratio(num, den, m)


def masked_box(a: np.ndarray, m: np.ndarray | None, window: int) -> np.ndarray:
    """Mean of ``a`` in a ``window`` box over the pixels of ``m`` (all pixels if None)."""
    k = (window, window)
    if m is None:
        return cv2.boxFilter(a, -1, k, borderType=cv2.BORDER_REFLECT)
    mf = m.astype(np.float32)
    num = cv2.boxFilter(a * mf, -1, k, borderType=cv2.BORDER_CONSTANT)
    den = cv2.boxFilter(mf, -1, k, borderType=cv2.BORDER_CONSTANT)
    return _ratio(num, den, m)


def erode(m: np.ndarray, radius: int) -> np.ndarray:
    """``m`` without a rim of ``radius`` pixels (a (2r+1) square structuring element)."""
    if radius <= 0 or m.all():
        return m
    k = np.ones((2 * radius + 1, 2 * radius + 1), np.uint8)
    u8 = np.ascontiguousarray(m).view(np.uint8)
    return cv2.erode(u8, k, borderType=cv2.BORDER_REPLICATE).view(bool)


def window_sums(integral: np.ndarray, rows, cols, half_lo: int, half_hi: int, shape):
    """Sums over the window [r - half_lo, r + half_hi] x [c - ...] from a cv2 integral image."""
    h, w = shape
    r0 = np.clip(rows - half_lo, 0, h)
    r1 = np.clip(rows + half_hi + 1, 0, h)
    c0 = np.clip(cols - half_lo, 0, w)
    c1 = np.clip(cols + half_hi + 1, 0, w)
    return integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]


def masked_box_at(a: np.ndarray, m: np.ndarray, rows, cols, window: int) -> np.ndarray:
    """:func:`masked_box` evaluated only at pixels (rows, cols), from integral images."""
    inside = np.where(m, a, 0.0).astype(np.float64)
    s = cv2.integral(inside, sdepth=cv2.CV_64F)
    n = cv2.integral(np.ascontiguousarray(m).view(np.uint8), sdepth=cv2.CV_64F)
    lo, hi = window // 2, (window - 1) // 2  # cv2.boxFilter's centred anchor
    return window_sums(s, rows, cols, lo, hi, m.shape) / window_sums(n, rows, cols, lo, hi, m.shape)
