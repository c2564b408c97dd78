"""Dots (stipples): detection, sizes, spacing and spectral character."""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ._validate import AnalysisError, as_mask, as_points, check_number
from .spectrum import low_frequency_ratio, point_power_spectrum
from .tone import luma

#: Fewest dots for which :func:`dot_stats` reports a spectral ratio.
MIN_SPECTRUM_DOTS = 16


class Dots(NamedTuple):
    """Detected dots: ``centroids`` (N, 2) as (x = column, y = row) pixels, ``areas`` (N,) px."""

    centroids: np.ndarray
    areas: np.ndarray


def find_dots(
    image,
    *,
    mask=None,
    threshold: float = 0.5,
    dark: bool = True,
    min_area: int = 1,
) -> Dots:
    """Find dots as 8-connected components of ink pixels inside ``mask``.

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        Colour or a scalar field in [0, 1].
    mask : array of bool (H, W), optional
        Where to look; ink outside the mask is ignored.
    threshold : float
        Ink is luma below (``dark=True``) or above (``dark=False``) this.
    dark : bool
        Dots are darker than the paper (stipple) rather than lighter.
    min_area : int
        Components smaller than this many pixels are dropped (specks).

    Examples
    --------
    >>> import numpy as np
    >>> img = np.ones((20, 20), np.float32); img[2:4, 2:4] = 0; img[10:13, 10:13] = 0
    >>> find_dots(img).areas.tolist()
    [4, 9]
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    threshold = check_number(threshold, "threshold")
    min_area = check_number(min_area, "min_area", low=1, integer=True)
    ink = ((lum < threshold) if dark else (lum > threshold)) & m
    n, _, stats, cents = cv2.connectedComponentsWithStats(ink.view(np.uint8), connectivity=8)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = areas >= min_area
    return Dots(cents[1:][keep].astype(np.float64), areas[keep].astype(np.int64))


def nearest_neighbor_distances(points) -> np.ndarray:
    """Distance from each point to its nearest other point (``scipy.spatial.cKDTree``).

    Examples
    --------
    >>> nearest_neighbor_distances([[0, 0], [3, 4], [10, 0]]).tolist()
    [5.0, 5.0, 8.06225774829855]
    """
    pts = as_points(points)
    if len(pts) < 2:
        raise AnalysisError(f"points: expected at least 2 points, got {len(pts)}")
    d, _ = cKDTree(pts).query(pts, k=2)
    return d[:, 1]


def _area(area, name="area") -> float:
    return check_number(area, name, low=0, low_open=True)


def normalized_min_distance(points, *, area: float) -> float:
    """Smallest nearest-neighbour distance over that of the densest packing.

    ``d_min / d_max`` with ``d_max = sqrt(2 A / (sqrt(3) N))``, the spacing
    of a hexagonal lattice of N points on area A (Lagae and Dutre 2008):
    near 0 for white noise, about 0.75 or more for good blue noise, 1 for a
    hexagonal lattice.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2) + 0.5
    >>> round(normalized_min_distance(g, area=100.0), 3)  # square grid
    0.931
    """
    pts = as_points(points)
    d_max = np.sqrt(2.0 * _area(area) / (np.sqrt(3.0) * len(pts)))
    return float(nearest_neighbor_distances(pts).min() / d_max)


def clark_evans_ratio(points, *, area: float) -> float:
    """Mean nearest-neighbour distance over its expectation for white noise, ``0.5 sqrt(A / N)``.

    About 1 for uniform random points, above 1 for regular (blue-noise)
    spacing (a hexagonal lattice gives 2.15), below 1 for clumps. No edge
    correction: small sets read slightly high.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.random.default_rng(0).random((4000, 2))
    >>> bool(0.95 < clark_evans_ratio(pts, area=1.0) < 1.1)
    True
    """
    pts = as_points(points)
    expected = 0.5 * np.sqrt(_area(area) / len(pts))
    return float(nearest_neighbor_distances(pts).mean() / expected)


def dot_stats(
    image,
    *,
    mask=None,
    threshold: float = 0.5,
    dark: bool = True,
    min_area: int = 1,
    cutoff: float = 0.5,
) -> dict[str, float]:
    """Count, sizes, spacing and spectrum of the dots in ``image``; see :func:`find_dots`.

    Returns
    -------
    dict
        ``count``; ``density`` (dots per 1000 masked pixels); ``ink_fraction``
        (ink pixels over masked pixels); ``mean_area``, ``median_area``
        (pixels); ``nn_mean`` (mean nearest-neighbour distance, px);
        ``clark_evans`` (:func:`clark_evans_ratio`); ``min_distance``
        (:func:`normalized_min_distance`); ``low_frequency_ratio`` of the
        dots' :func:`~tonekit.analysis.spectrum.point_power_spectrum` with
        ``cutoff`` in units of the mean-spacing frequency (about 1 for
        random dots, well below 1 for blue noise). Spacing and spectrum
        values are NaN with fewer than 3 dots, the spectral ratio with
        fewer than :data:`MIN_SPECTRUM_DOTS`.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.ones((32, 32), np.float32); img[4::8, 4::8] = 0
    >>> dot_stats(img)["count"]
    16.0
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    dots = find_dots(lum, mask=m, threshold=threshold, dark=dark, min_area=min_area)
    area = float(np.count_nonzero(m))
    n = len(dots.areas)
    nan = float("nan")
    out = {
        "count": float(n),
        "density": 1000.0 * n / area,
        "ink_fraction": float(dots.areas.sum() / area),
        "mean_area": float(dots.areas.mean()) if n else nan,
        "median_area": float(np.median(dots.areas)) if n else nan,
        "nn_mean": nan,
        "clark_evans": nan,
        "min_distance": nan,
        "low_frequency_ratio": nan,
    }
    if n >= 3:
        nn = nearest_neighbor_distances(dots.centroids)
        out["nn_mean"] = float(nn.mean())
        out["clark_evans"] = clark_evans_ratio(dots.centroids, area=area)
        out["min_distance"] = normalized_min_distance(dots.centroids, area=area)
    # A spectrum of a handful of dots (or of a few dark regions) means nothing.
    if n >= MIN_SPECTRUM_DOTS:
        h, w = lum.shape
        f, p = point_power_spectrum(dots.centroids, domain=(w, h), mask=m)
        if np.any((f > 0) & (f <= cutoff)) and np.any(f > cutoff):
            out["low_frequency_ratio"] = low_frequency_ratio(f, p, cutoff=cutoff)
    return out
