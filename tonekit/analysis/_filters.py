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
