"""Stroke orientation and coherence from the structure tensor.

Convention: an orientation is the direction *along* a stroke (the direction
of least intensity change), in degrees in [0, 180), measured
counter-clockwise from the image's +x axis (to the right) with y pointing
*up* the image, as on a plot. Horizontal strokes are 0 degrees, vertical
strokes 90, strokes from bottom-left to top-right 45.

Coherence ``(l1 - l2) / (l1 + l2)`` of the tensor's eigenvalues is 1 for a
single straight orientation and 0 for isotropic structure.
"""

from __future__ import annotations

import cv2
import numpy as np

from ._filters import erode, masked_gaussian
from ._validate import as_mask, check_number
from .tone import luma


def _tensor(lum: np.ndarray, sigma: float, rho: float, m: np.ndarray | None = None):
    if sigma > 0:
        lum = masked_gaussian(lum, m, sigma)
    # Only gradients whose 3x3 stencil lies inside the mask: a silhouette
    # against the background is not a stroke.
    inside = None if m is None else erode(m, 1).astype(np.float32)
    products = _gradient_products(lum, inside)
    if rho > 0:
        products = tuple(integrate(j, rho) for j in products)
    return products


def _gradient_products(smoothed: np.ndarray, inside: np.ndarray | None):
    """Jxx, Jxy, Jyy before integration, from the pre-blurred luma.

    ``inside``: float 0/1 weights of the gradients kept, or None for all.
    """
    gx = cv2.Scharr(smoothed, cv2.CV_32F, 1, 0, borderType=cv2.BORDER_REFLECT)
    # Minus (scale -1, exact): rows grow downwards, the convention's y grows upwards.
    gy = cv2.Scharr(smoothed, cv2.CV_32F, 0, 1, scale=-1.0, borderType=cv2.BORDER_REFLECT)
    if inside is not None:  # in place; cv2's element-wise ops beat NumPy's here
        cv2.multiply(gx, inside, dst=gx)
        cv2.multiply(gy, inside, dst=gy)
    return cv2.multiply(gx, gx), cv2.multiply(gx, gy), cv2.multiply(gy, gy)


def integrate(j: np.ndarray, rho: float) -> np.ndarray:
    """One tensor component averaged over the integration scale ``rho``."""
    return cv2.GaussianBlur(j, (0, 0), rho, borderType=cv2.BORDER_REFLECT)


#: Tensor trace (squared Scharr gradient) below which a pixel counts as flat:
#: a luma slope of about 1e-5 per pixel, float rounding rather than structure.
_FLAT = 1e-7


def _orientation_coherence(jxx, jxy, jyy):
    # Gradient direction is 0.5 * atan2(2 Jxy, Jxx - Jyy); strokes run across it.
    theta = 0.5 * np.degrees(np.arctan2(2.0 * jxy, jxx - jyy)) + 90.0
    theta = np.mod(theta, 180.0)
    trace = jxx + jyy
    diff = np.sqrt((jxx - jyy) ** 2 + 4.0 * jxy * jxy)
    with np.errstate(divide="ignore", invalid="ignore"):
        coh = np.where(trace > _FLAT, diff / trace, 0.0)
    return theta, np.clip(coh, 0.0, 1.0), trace


def orientation_field(image, *, sigma: float = 1.0, rho: float = 3.0):
    """Per-pixel stroke orientation, coherence and gradient energy.

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        Colour or a scalar field.
    sigma : float
        Gaussian pre-blur (noise scale) in pixels before the gradient; 0 for none.
    rho : float
        Integration scale in pixels: the window the tensor is averaged over.

    Returns
    -------
    orientation : ndarray (H, W) float32
        Degrees in [0, 180), convention in the module docstring.
    coherence : ndarray (H, W) float32
        In [0, 1]; 0 where the image is flat.
    energy : ndarray (H, W) float32
        Trace of the tensor (local squared gradient).

    Examples
    --------
    >>> import numpy as np
    >>> stripes = np.tile(np.sin(np.arange(32) / 2.0), (32, 1)).astype(np.float32)
    >>> theta, coh, _ = orientation_field(stripes)
    >>> round(float(theta[16, 16]))  # vertical stripes: strokes run up
    90
    """
    lum = luma(image)
    sigma = check_number(sigma, "sigma", low=0)
    rho = check_number(rho, "rho", low=0)
    theta, coh, trace = _orientation_coherence(*_tensor(lum, sigma, rho))
    return theta.astype(np.float32), coh.astype(np.float32), trace.astype(np.float32)


def stroke_orientation(
    image, *, mask=None, sigma: float = 1.0, rho: float = 3.0
) -> dict[str, float]:
    """Dominant stroke orientation and how coherent the strokes are, inside ``mask``.

    Only structure inside the mask counts: the pre-blur averages over masked
    pixels and gradients whose stencil crosses the mask's edge are dropped,
    so a silhouette is not taken for a stroke.

    Returns
    -------
    dict
        ``orientation``: dominant orientation in degrees [0, 180) (module
        convention), from the structure tensor summed over the mask; NaN
        where the masked region is flat.
        ``coherence``: coherence of that summed tensor, in [0, 1]: high when
        one orientation dominates the whole region.
        ``local_coherence``: energy-weighted mean of the per-pixel coherence
        (window ``rho``), in [0, 1]: high when strokes are locally straight
        even if their direction turns across a curved surface.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:64, :64]
    >>> stripes = (0.5 + 0.5 * np.sin(yy / 2.0)).astype(np.float32)
    >>> r = stroke_orientation(stripes)
    >>> round(r["orientation"]), r["coherence"] > 0.9
    (0, True)
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    sigma = check_number(sigma, "sigma", low=0)
    rho = check_number(rho, "rho", low=0)
    jxx, jxy, jyy = _tensor(lum, sigma, rho, None if m.all() else m)
    return _summary(jxx, jxy, jyy, m)


def _summary(jxx, jxy, jyy, m) -> dict[str, float]:
    """:func:`stroke_orientation`'s numbers from the integrated tensor and the mask."""
    m8 = np.ascontiguousarray(m).view(np.uint8)
    # Masked means with cv2 (SIMD, no gathers); sums are means times the count.
    sxx, sxy, syy = (cv2.mean(a, mask=m8)[0] for a in (jxx, jxy, jyy))
    trace = sxx + syy
    if trace <= _FLAT:  # no structure at all: no orientation
        return {"orientation": float("nan"), "coherence": 0.0, "local_coherence": 0.0}
    theta, coh, _ = _orientation_coherence(np.float64(sxx), np.float64(sxy), np.float64(syy))
    # Energy-weighted mean of the local coherence diff / trace is sum(diff) / sum(trace),
    # diff = |(Jxx - Jyy, 2 Jxy)|, the eigenvalue gap.
    diff = cv2.magnitude(cv2.subtract(jxx, jyy), cv2.multiply(jxy, 2.0))
    local_coh = float(min(cv2.mean(diff, mask=m8)[0] / trace, 1.0))
    return {
        "orientation": float(theta),
        "coherence": float(coh),
        "local_coherence": local_coh,
    }
