"""Tone: luma and luminance, their statistics, distinct tone levels and local contrast."""

from __future__ import annotations

import warnings

import cv2
import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

try:  # scipy keeps the class in a private module; silence its base class if it moves
    from scipy.signal._peak_finding_utils import PeakPropertyWarning
except ImportError:  # pragma: no cover
    PeakPropertyWarning = RuntimeWarning

from ._filters import sums_at, window_index
from ._validate import as_image, as_mask, check_number, sample_indices

#: Rec. 709 weights: on linear RGB for luminance (as ``tonekit.generators.color.LUMA_709``),
#: on sRGB-encoded RGB for luma.
LUMA_709 = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)

_LUT_SIZE = 65536


def _srgb_decode_exact(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


# sRGB decoding through a 16-bit look-up table: exact for 8- and 16-bit data
# (error < 3e-5 otherwise) and several times faster than a float power.
_DECODE_LUT = _srgb_decode_exact(np.linspace(0.0, 1.0, _LUT_SIZE)).astype(np.float32)


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """Decode sRGB values in [0, 1] (clipped) to linear light, float32.

    Examples
    --------
    >>> import numpy as np
    >>> srgb_to_linear(np.array([0.0, 1.0, 2.0])).tolist()
    [0.0, 1.0, 1.0]
    """
    c = np.ascontiguousarray(c, dtype=np.float32)
    # cv2 rounds and saturates to uint16 in one pass: the LUT index with the
    # clipping done for free (one channel, so the scale applies to every value).
    idx = cv2.multiply(c.reshape(-1, 1), 1.0, scale=float(_LUT_SIZE - 1), dtype=cv2.CV_16U)
    return np.take(_DECODE_LUT, idx).reshape(c.shape)


def luminance(image, *, srgb: bool = True) -> np.ndarray:
    """Relative (linear-light) luminance of an image, ``(H, W)`` float32.

    The physical quantity, as :func:`tonekit.generators.color.luminance`. The
    metrics measure :func:`luma` instead; pass ``luminance(image)`` to any
    of them to measure linear luminance.

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        ``(H, W)``: a scalar quantity, returned as it is (any range).
        ``C = 1`` or ``2`` (grey, grey + alpha): the grey channel.
        ``C >= 3``: Rec. 709 luminance of the RGB channels; alpha is ignored.
    srgb : bool
        The colour is sRGB-encoded (the toolkit's convention) and is decoded
        to linear light first.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(luminance(np.full((2, 2, 3), 0.5, np.float32))[0, 0]), 3)
    0.214
    """
    img = as_image(image)
    if img.ndim == 2:
        return img
    if img.shape[2] < 3:
        grey = img[..., 0]
        return srgb_to_linear(grey) if srgb else np.clip(grey, 0.0, 1.0)
    rgb = img[..., :3]
    rgb = srgb_to_linear(rgb) if srgb else np.clip(rgb, 0.0, 1.0)
    return cv2.transform(np.ascontiguousarray(rgb), LUMA_709[None, :])


def luma(image) -> np.ndarray:
    """Luma Y' of an image: Rec. 709 weights on the sRGB-*encoded* values, ``(H, W)`` float32.

    What every metric measures on a colour image: the grey level as it is
    stored and seen (sRGB grey 0.5 has luma 0.5), roughly perceptually
    uniform, so thresholds such as "dots are darker than 0.5" or "an edge is
    a step of 0.2" read the same in shadows and highlights (linear luminance
    would crush dark strokes: sRGB 0.2 is luminance 0.03).

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        ``(H, W)``: a scalar quantity (an AOV, or :func:`luminance` of an
        image), returned as it is. ``C = 1`` or ``2``: the grey channel.
        ``C >= 3``: the weighted RGB; alpha is ignored.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(luma(np.full((2, 2, 3), 0.5, np.float32))[0, 0]), 3)
    0.5
    """
    img = as_image(image)
    if img.ndim == 2:
        return img
    if img.shape[2] < 3:
        return np.ascontiguousarray(img[..., 0])
    # A dot product with the weights (0 for alpha): no copy of the RGB channels,
    # and (as a matrix-vector product) 5x faster than cv2.transform.
    weights = np.zeros(img.shape[2], np.float32)
    weights[:3] = LUMA_709
    return img @ weights


def luminance_stats(image, *, mask=None, percentiles=(5, 25, 50, 75, 95)) -> dict[str, float]:
    """Mean, standard deviation, extremes and percentiles of luma inside ``mask``.

    Colour is reduced to :func:`luma`; pass ``luminance(image)`` for linear luminance.

    Returns
    -------
    dict
        ``mean``, ``std``, ``min``, ``max`` and ``p<q>`` for each percentile q.

    Examples
    --------
    >>> import numpy as np
    >>> luminance_stats(np.full((4, 4), 0.25, np.float32))["mean"]
    0.25
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    for q in percentiles:
        check_number(q, "percentiles", low=0, high=100)
    v = lum[m].astype(np.float64)
    out = {
        "mean": float(v.mean()),
        "std": float(v.std()),
        "min": float(v.min()),
        "max": float(v.max()),
    }
    if len(percentiles):
        for q, p in zip(percentiles, np.percentile(v, list(percentiles)), strict=True):
            out[f"p{q:g}"] = float(p)
    return out


def tone_modes(
    image,
    *,
    mask=None,
    bins: int = 256,
    min_fraction: float = 0.02,
    smooth: float = 2.0,
    min_dip: float = 0.5,
    peak_width: float = 0.02,
) -> tuple[np.ndarray, np.ndarray]:
    """The distinct tone levels of an image: modes of its luma histogram.

    A level is a peak of the (lightly smoothed) luma histogram that
    (a) stands out: its prominence (against the lowest point within
    ``3 * peak_width`` either side) is at least ``min_dip`` of its height, and
    (b) is populated: at least ``min_fraction`` of the masked pixels lie
    within ``peak_width`` of it. Antialiased edges spread a few pixels thinly
    between two levels and noise widens a level into a bump; neither adds a
    level.

    Parameters
    ----------
    image : array, (H, W) or (H, W, C)
        Colour (its :func:`luma` is used) or a scalar field in [0, 1].
    mask : array of bool, (H, W), optional
        Pixels to count; default all.
    bins : int
        Histogram bins over [0, 1]; values outside are clipped.
    min_fraction : float
        Smallest share of the masked pixels a level must hold.
    smooth : float
        Gaussian smoothing of the histogram, in bins.
    min_dip : float in (0, 1]
        Smallest prominence of a peak, relative to its height.
    peak_width : float
        Half-width, in grey level, of the window that counts a peak's pixels;
        also the resolution: peaks closer than this are one level.

    Returns
    -------
    levels : ndarray, (K,)
        Luminance of each level (its peak), ascending.
    fractions : ndarray, (K,)
        Share of the masked pixels in each level's basin, the histogram
        between the valleys either side (sums to 1).

    Examples
    --------
    >>> import numpy as np
    >>> img = np.repeat(np.array([0.1, 0.5, 0.9], np.float32), 10)[None].repeat(8, 0)
    >>> levels, fractions = tone_modes(img)
    >>> len(levels)
    3
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    bins = check_number(bins, "bins", low=4, integer=True)
    min_fraction = check_number(min_fraction, "min_fraction", low=0, high=1)
    smooth = check_number(smooth, "smooth", low=0)
    min_dip = check_number(min_dip, "min_dip", low=0, high=1, low_open=True)
    peak_width = check_number(peak_width, "peak_width", low=0, high=0.5)

    v = lum[m] if not m.all() else lum.ravel()
    idx = (np.clip(v, 0.0, 1.0) * np.float32(bins - 1) + np.float32(0.5)).astype(np.intp)
    hist = np.bincount(idx, minlength=bins).astype(np.float64)
    total = hist.sum()
    # Pad with zeros (wider than the smoothing) so that a level at exactly 0
    # or 1 is a full peak with a valley on both sides.
    pad = int(np.ceil(4 * smooth)) + 2
    raw = np.pad(hist, pad)
    h = raw
    if smooth > 0:
        h = gaussian_filter1d(h, smooth, mode="constant")
    half = max(1, int(round(peak_width * (bins - 1))))
    # Levels closer than peak_width are one level: the highest peak wins.
    # Prominence is measured within +-3 peak_width: without a window, equal
    # ripples on a smooth gradient's flat histogram all get full prominence.
    with warnings.catch_warnings():
        # A peak whose window holds nothing lower has prominence 0 and scipy warns
        # (PeakPropertyWarning); such a peak fails the min_dip test below, as it should.
        warnings.simplefilter("ignore", PeakPropertyWarning)
        peaks, props = find_peaks(h, prominence=0, distance=half + 1, wlen=6 * half + 1)
    keep = props["prominences"] >= min_dip * h[peaks]
    # Population of a peak: the raw pixels within +-peak_width of it. A local
    # window, not the whole basin, so that thin antialiasing ramps between two
    # levels (many tiny spikes) can never pool into a level of their own.
    cum = np.concatenate([[0.0], np.cumsum(raw)])
    lo = np.clip(peaks - half, 0, len(h))
    hi = np.clip(peaks + half + 1, 0, len(h))
    local = (cum[hi] - cum[lo]) / max(total, 1.0)
    peaks = peaks[keep & (local >= min_fraction)]
    if len(peaks) == 0:  # everything spread thinly: report the most common value
        peaks = np.array([int(np.argmax(h))])
    # Every pixel belongs to the level whose basin (between valleys) holds it.
    cuts = [0] + [
        a + int(np.argmin(h[a : b + 1])) for a, b in zip(peaks[:-1], peaks[1:], strict=True)
    ]
    cuts.append(len(h))
    mass = np.array([raw[a:b].sum() for a, b in zip(cuts[:-1], cuts[1:], strict=True)]) / max(
        total, 1.0
    )
    levels = (np.asarray(peaks) - pad).clip(0, bins - 1) / (bins - 1)
    return levels.astype(np.float64), np.asarray(mass, dtype=np.float64)


def tone_levels(image, *, mask=None, **kwargs) -> int:
    """Number of distinct tone levels inside ``mask``; see :func:`tone_modes`.

    Examples
    --------
    >>> import numpy as np
    >>> bands = np.repeat(np.linspace(0, 1, 4, dtype=np.float32), 16)[None].repeat(4, 0)
    >>> tone_levels(bands)
    4
    """
    return len(tone_modes(image, mask=mask, **kwargs)[0])


def local_contrast_map(image, *, mask=None, window: int = 15) -> np.ndarray:
    """RMS contrast (standard deviation of luma) in a ``window`` x ``window`` box.

    Only masked pixels enter each window, so a silhouette against the
    background does not count as contrast. Outside the mask the map is 0.

    Examples
    --------
    >>> import numpy as np
    >>> float(local_contrast_map(np.zeros((8, 8), np.float32), window=3).max())
    0.0
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    window = check_number(window, "window", low=1, integer=True)
    mf = m.astype(np.float32)
    k = (window, window)
    # Box sums of m, m*L and m*L^2 give the masked local mean and variance.
    n = cv2.boxFilter(mf, -1, k, normalize=True, borderType=cv2.BORDER_CONSTANT)
    s1 = cv2.boxFilter(mf * lum, -1, k, normalize=True, borderType=cv2.BORDER_CONSTANT)
    s2 = cv2.boxFilter(mf * lum * lum, -1, k, normalize=True, borderType=cv2.BORDER_CONSTANT)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = s1 / n
        var = s2 / n - mean * mean
    out = np.sqrt(np.clip(np.nan_to_num(var), 0.0, None))
    out[~m] = 0.0
    return out.astype(np.float32, copy=False)


def local_contrast(
    image,
    *,
    mask=None,
    window: int = 15,
    max_samples: int | None = None,
    rng=0,
) -> float:
    """Mean RMS contrast over the masked pixels; see :func:`local_contrast_map`.

    Computed from integral images at the masked pixels (the same numbers
    as the map). ``max_samples`` evaluates it at a random subset of that
    many masked pixels instead (a mean: +-0.5 % at 20 000), with ``rng``.

    Examples
    --------
    >>> import numpy as np
    >>> checker = (np.indices((16, 16)).sum(0) % 2).astype(np.float32)
    >>> round(local_contrast(checker, window=4), 2)
    0.5
    """
    lum = luma(image)
    m = as_mask(mask, lum.shape)
    window = check_number(window, "window", low=1, integer=True)
    flat = np.flatnonzero(m)
    pick = sample_indices(flat.size, max_samples, rng)
    if pick is not None:
        flat = flat[pick]
    rows, cols = np.divmod(flat, lum.shape[1])
    return _local_contrast_at(lum, m, rows, cols, window)


def _local_contrast_at(lum, m, rows, cols, window: int, inside=None) -> float:
    """:func:`local_contrast` at the pixels (rows, cols); ``inside``: luma * mask if at hand."""
    if inside is None:
        inside = cv2.multiply(lum, m.astype(np.float32))
    # float32 in, float64 sums and squares: the same numbers as float64 input.
    s1, s2 = cv2.integral2(inside, sdepth=cv2.CV_64F, sqdepth=cv2.CV_64F)
    n = cv2.integral(np.ascontiguousarray(m).view(np.uint8))  # int32: exact counts
    # Same window placement as cv2.boxFilter's default anchor (the centre).
    index = window_index(rows, cols, window // 2, (window - 1) // 2, lum.shape)
    cnt = sums_at(n, index)
    mean = sums_at(s1, index) / cnt
    var = sums_at(s2, index) / cnt - mean * mean
    return float(np.sqrt(np.clip(var, 0.0, None)).mean())
