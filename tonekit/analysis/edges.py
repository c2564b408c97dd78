"""Edges and high-frequency energy: Canny edge density, Laplacian variance, DoG energy."""

from __future__ import annotations

import cv2
import numpy as np

from ._filters import erode, masked_gaussian
from ._validate import as_mask, check_number
from .tone import luma

#: Response of the 3x3 Sobel pair (L2 magnitude) to a unit step of grey level.
_SOBEL_STEP = 4.0 * 255.0


def to_u8(lum: np.ndarray) -> np.ndarray:
    """A [0, 1] field as uint8 for OpenCV, rounded and clipped."""
    # Rounding and clipping, never a bare astype (README, "Conventions").
    return np.clip(lum * 255.0 + 0.5, 0, 255).astype(np.uint8)


def edge_map(image, *, low: float = 0.08, high: float = 0.2, sigma: float = 0.0) -> np.ndarray:
    """Canny edges of the :func:`~tonekit.analysis.luma`, ``(H, W)`` bool.

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        Colour or a scalar field in [0, 1].
    low, high : float
        Hysteresis thresholds in units of a luma step: ``high=0.2``
        keeps edges where a sharp step of 0.2 (on the [0, 1] scale) or more
        occurs. (Internally scaled by the 3x3 Sobel gain, 4 * 255.)
    sigma : float
        Gaussian pre-blur in pixels (0: none).

    Examples
    --------
    >>> import numpy as np
    >>> step = np.zeros((16, 16), np.float32); step[:, 8:] = 1
    >>> bool(edge_map(step)[:, 7:9].any(axis=1).all())
    True
    """
    lum = luma(image)
    low = check_number(low, "low", low=0)
    high = check_number(high, "high", low=low)
    sigma = check_number(sigma, "sigma", low=0)
    if sigma > 0:
        lum = cv2.GaussianBlur(lum, (0, 0), sigma)
    edges = cv2.Canny(to_u8(lum), low * _SOBEL_STEP, high * _SOBEL_STEP, L2gradient=True)
    return edges > 0


def edge_density(
    image, *, mask=None, low: float = 0.08, high: float = 0.2, sigma: float = 0.0
) -> float:
    """Fraction of the masked pixels that are Canny edges; see :func:`edge_map`.

    A silhouette counts as an edge where the mask includes it: erode the
    coverage mask (as :func:`~tonekit.analysis.frame_report` does) to
    measure only the interior.

    Examples
    --------
    >>> import numpy as np
    >>> edge_density(np.zeros((8, 8), np.float32))
    0.0
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    edges = edge_map(lum, low=low, high=high, sigma=sigma)
    return float(np.count_nonzero(edges & m) / np.count_nonzero(m))


def laplacian_map(image) -> np.ndarray:
    """The 4-neighbour Laplacian of the luma, ``(H, W)`` float32 (reflected border)."""
    lum = luma(image)
    return cv2.Laplacian(lum, cv2.CV_32F, ksize=1, borderType=cv2.BORDER_REFLECT)


def laplacian_variance(image, *, mask=None) -> float:
    """Variance of the Laplacian of the luma: a sharpness / fine-detail energy.

    Taken over the masked pixels whose 3x3 neighbourhood lies in the mask
    (the whole mask if it is too thin for that), so a silhouette against
    the background does not count.

    Examples
    --------
    >>> import numpy as np
    >>> laplacian_variance(np.full((8, 8), 0.5, np.float32))
    0.0
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    return _laplacian_var(lum, laplacian_support(m))


def laplacian_support(m: np.ndarray, inner: np.ndarray | None = None) -> np.ndarray:
    """The pixels :func:`laplacian_variance` measures: ``m`` less a 1 px rim (or all of ``m``).

    ``inner``: ``erode(m, 1)``, if the caller has it.
    """
    inner = erode(m, 1) if inner is None else inner
    return inner if inner.any() else m


def _laplacian_var(lum: np.ndarray, support: np.ndarray) -> float:
    lap = laplacian_map(lum)
    _, std = cv2.meanStdDev(lap, mask=np.ascontiguousarray(support).view(np.uint8))
    return float(std[0, 0]) ** 2


def dog_map(image, *, mask=None, sigma: float = 1.0, ratio: float = 1.6) -> np.ndarray:
    """Band-pass (difference of Gaussians) response of the luma, ``(H, W)`` float32.

    ``G(sigma) - G(ratio * sigma)``: keeps structure of roughly
    ``2 * sigma`` to ``2 * ratio * sigma`` pixels. Square it for energy.
    With a ``mask`` both Gaussians average over the masked pixels only
    (normalised convolution), so a silhouette against the background adds
    no energy; the map is 0 outside the mask.

    Examples
    --------
    >>> import numpy as np
    >>> float(np.abs(dog_map(np.full((8, 8), 0.3, np.float32))).max()) < 1e-6
    True
    """
    lum = luma(image)
    m = None if mask is None else as_mask(mask, lum.shape)
    sigma = check_number(sigma, "sigma", low=0, low_open=True)
    ratio = check_number(ratio, "ratio", low=1, low_open=True)
    return masked_gaussian(lum, m, sigma) - masked_gaussian(lum, m, sigma * ratio)


def dog_energy(image, *, mask=None, sigma: float = 1.0, ratio: float = 1.6) -> float:
    """Mean squared DoG response inside ``mask`` (see :func:`dog_map`): band-pass energy.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> noise = rng.random((64, 64)).astype(np.float32)
    >>> dog_energy(noise) > dog_energy(np.full((64, 64), 0.5, np.float32))
    True
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    d = dog_map(lum, mask=None if m.all() else m, sigma=sigma, ratio=ratio)
    return _mean_square(d, np.count_nonzero(m))


def _mean_square(d: np.ndarray, n: int) -> float:
    """Mean of d^2 over the mask, for a map that is 0 outside it (as :func:`dog_map`'s)."""
    # An unmasked sum of squares in double: several times faster than a masked mean.
    return float(cv2.norm(d, cv2.NORM_L2SQR) / n)
