"""Radially averaged power spectra of images and of point sets (dot positions)."""

from __future__ import annotations

import numpy as np
import scipy.fft

from ._validate import AnalysisError, as_mask, as_points, check_choice, check_number
from .tone import luma


def _radial_mean(r: np.ndarray, power: np.ndarray, width: float, r_max: float):
    keep = (r > 0) & (r <= r_max)
    idx = np.floor(r[keep] / width + 0.5).astype(np.intp)  # ring k holds radii near k * width
    sums = np.bincount(idx, weights=power[keep])
    counts = np.bincount(idx)
    ok = counts > 0
    ok[0] = False  # the DC ring is excluded (radius 0 is dropped above)
    rings = np.nonzero(ok)[0]
    return rings * width, sums[ok] / counts[ok]


def radial_power_spectrum(image, *, mask=None):
    """Radially averaged power spectrum of the luma inside ``mask``.

    The masked mean is removed and pixels outside the mask are set to 0
    before the FFT; power is normalised by the number of masked pixels, so a
    white-noise image of variance s^2 has a flat spectrum of about s^2.

    Returns
    -------
    freqs : ndarray
        Ring centres in cycles per pixel (0 < f <= 0.5 * sqrt(2)).
    power : ndarray
        Mean power in each ring.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> f, p = radial_power_spectrum(rng.random((64, 64)).astype(np.float32))
    >>> bool(abs(p.mean() - 1 / 12) < 0.01)  # uniform noise: variance 1/12
    True
    """
    lum = luma(image).astype(np.float64)
    m = as_mask(mask, lum.shape)
    h, w = lum.shape
    field = np.where(m, lum - lum[m].mean(), 0.0)
    power = np.abs(np.fft.rfft2(field)) ** 2 / np.count_nonzero(m)
    fy = np.fft.fftfreq(h)[:, None]
    fx = np.fft.rfftfreq(w)[None, :]
    r = np.hypot(fx, fy)
    return _radial_mean(r.ravel(), power.ravel(), 1.0 / min(h, w), np.inf)


def point_power_spectrum(
    points, *, domain, mask=None, max_frequency: float = 2.0, method: str = "auto"
):
    """Radially averaged periodogram of a point set, normalised so white noise is 1.

    The periodogram ``P(f) = |sum_j exp(-2 pi i f.p_j) - (N / A) M(f)|^2 / N``
    is evaluated at the harmonics of the domain (f = (kx / W, ky / H)),
    where ``M`` is the Fourier transform of the sampling window (the mask, or
    the whole domain). Subtracting the window term removes the window's own
    spectrum, so points confined to a mask of any shape still give 1 for
    white noise (uniform random points), less than 1 at low frequencies for
    blue noise and jittered grids, and more for clumped points.

    Parameters
    ----------
    points : array (N, 2)
        (x, y) positions in pixels: x = column, y = row, in [0, W) x [0, H).
    domain : (width, height)
        Size of the domain in pixels.
    mask : array of bool (H, W), optional
        Where points could have been placed; default the whole domain.
    max_frequency : float
        Highest frequency, in units of ``f0 = sqrt(N / A)`` (the mean-spacing
        frequency; A = area of the window in pixels).
    method : {"auto", "direct", "fft"}
        ``direct`` sums over the exact positions (cost N x harmonics);
        ``fft`` bins the points to the nearest pixel and uses one FFT of the
        domain (cost independent of N); ``auto`` picks the cheaper.

    Returns
    -------
    freqs : ndarray
        Ring centres in units of ``f0`` (dimensionless: 1 is the spacing of a
        regular grid of the same density).
    power : ndarray
        Mean normalised power in each ring.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> pts = rng.random((2000, 2)) * 128
    >>> f, p = point_power_spectrum(pts, domain=(128, 128))
    >>> bool(0.8 < p.mean() < 1.2)
    True
    """
    pts = as_points(points)
    if len(pts) < 2:
        raise AnalysisError(f"points: expected at least 2 points, got {len(pts)}")
    try:
        width, height = (int(v) for v in domain)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(f"domain: expected (width, height), got {domain!r}") from exc
    if width < 2 or height < 2:
        raise AnalysisError(f"domain: expected sizes >= 2, got {domain!r}")
    max_frequency = check_number(max_frequency, "max_frequency", low=0, low_open=True)
    method = check_choice(method, "method", ("auto", "direct", "fft"))
    m = as_mask(mask, (height, width))
    n = len(pts)
    area = float(np.count_nonzero(m))
    f0 = np.sqrt(n / area)
    kx_max = min(int(np.ceil(max_frequency * f0 * width)), width // 2)
    ky_max = min(int(np.ceil(max_frequency * f0 * height)), height // 2)
    # Half plane kx >= 0 (P(-f) = P(f) for real data), every ky.
    kx = np.arange(0, kx_max + 1)
    ky = np.arange(-ky_max, ky_max + 1)
    full = bool(m.all())
    direct_cost = n * kx.size * ky.size
    fft_cost = 8 * width * height * np.log2(width * height)
    if method == "direct" or (method == "auto" and direct_cost <= fft_cost):
        # Exact positions. Separable: exp(-2 pi i (kx x / W + ky y / H)) = ex[:, kx] ey[:, ky].
        ex = np.exp(-2j * np.pi * np.outer(pts[:, 0], kx) / width)
        ey = np.exp(-2j * np.pi * np.outer(pts[:, 1], ky) / height)
        s = ey.T @ ex  # (ky, kx)
        if not full:  # the window's transform at the same harmonics
            win = scipy.fft.rfft2(m.astype(np.float32), workers=-1)
            s -= (n / area) * win[np.ix_(ky % height, kx)]
    else:
        # Many points: put them on the pixel grid (nearest pixel, a sub-pixel
        # shift that only matters near the Nyquist frequency) and use one FFT.
        cols = np.clip(np.rint(pts[:, 0]).astype(np.intp), 0, width - 1)
        rows = np.clip(np.rint(pts[:, 1]).astype(np.intp), 0, height - 1)
        field = np.bincount(rows * width + cols, minlength=width * height).astype(np.float32)
        field = field.reshape(height, width) - np.float32(n / area) * m
        s = scipy.fft.rfft2(field, workers=-1)[np.ix_(ky % height, kx)]
    power = np.abs(s) ** 2 / n
    r = np.hypot(kx[None, :] / width, ky[:, None] / height) / f0
    return _radial_mean(r.ravel(), power.ravel(), 1.0 / (f0 * max(width, height)), max_frequency)


def low_frequency_ratio(freqs, power, *, cutoff: float) -> float:
    """Mean power at ``0 < f <= cutoff`` over mean power at ``f > cutoff``.

    About 1 for white noise; much less than 1 for blue noise (energy pushed
    to high frequencies); more than 1 for smooth or clumped signals.

    Examples
    --------
    >>> low_frequency_ratio([1, 2, 3, 4], [0.1, 0.1, 1.0, 1.0], cutoff=2)
    0.1
    """
    f = np.asarray(freqs, dtype=np.float64)
    p = np.asarray(power, dtype=np.float64)
    if f.shape != p.shape or f.ndim != 1:
        raise AnalysisError(
            f"freqs, power: expected two 1-D arrays of one length, got {f.shape} and {p.shape}"
        )
    cutoff = check_number(cutoff, "cutoff", low=0, low_open=True)
    low = p[(f > 0) & (f <= cutoff)]
    high = p[f > cutoff]
    if low.size == 0 or high.size == 0:
        raise AnalysisError(
            f"cutoff: {cutoff} leaves an empty band (frequencies span {f.min():g}..{f.max():g})"
        )
    hi = high.mean()
    return float(low.mean() / hi) if hi > 0 else float("inf")
