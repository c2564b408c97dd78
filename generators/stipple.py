"""Stippling: blue-noise dots whose density follows darkness along the tone axis.

One progressive blue-noise point set covers the texture (see
:mod:`generators._bluenoise`): its points are ranked so that every prefix is
itself blue noise. A point of rank i (of N) is drawn as a dot where the local
darkness allows it, ``i / N < 1 - x`` at its own tone x. So

* density falls linearly from x = 0 (all N dots' worth, nominal coverage
  ``darkness``) to none at x = 1, and the dots are blue noise at every tone;
* dots are **nested**: a dot present at a lighter tone is present, at the
  same place, at every darker one, so in a renderer the stipple stays put as
  the light moves and only gains or loses dots;
* ``relax_iterations`` > 0 adds Secord's (2002) weighted Voronoi (Lloyd)
  relaxation, with weights = darkness, for more even spacing; it moves the
  dots a little, so nesting then holds only approximately.

Along the detail axis (row 0 = D = 1, small crisp dots) ``detail_mode``
picks what abstraction does, with strength ``s = D ** detail_gamma``:
``thin`` shrinks dots (radius times s), ``fade`` scales ink by s,
``flatten`` blends dots into their columns' mean tone, ``transparent``
multiplies alpha by s (Fig. 16: far parts transparent), ``none`` nothing.
With ``wrap=True`` dots wrap around the top and bottom edges, so the texture
tiles along y; the tone axis is never wrapped (x = 0 and x = 1 differ).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ._bluenoise import (
    hex_spacing,
    lloyd_relax,
    normalized_min_distance,
    progressive_points,
    radial_power_spectrum,
)
from ._ink import DETAIL_MODES, INK, PAPER, ink_params  # noqa: F401  (DETAIL_MODES: public)
from ._registry import Param, register
from ._strokes import discs_log_transmission, shade_coverage
from ._texture import detail_axis
from ._validate import ParameterError, as_rng, check_number, check_shape

__all__ = [
    "blue_noise_points",
    "lloyd_relax",
    "normalized_min_distance",
    "radial_power_spectrum",
    "stipple",
]


#: Largest point set blue_noise_points will build (candidates included).
_MAX_POINTS = 2_000_000

PARAMS = [
    Param(
        "darkness",
        "float",
        0.6,
        "nominal ink coverage at x = 0 (sets the dot count)",
        low=0.0,
        high=2.0,
    ),
    Param("dot_radius", "float", 1.25, "dot radius in pixels at full detail", low=0.3, high=32.0),
    Param("relax_iterations", "int", 0, "weighted Lloyd (Secord 2002) iterations", low=0, high=200),
    *ink_params("dot"),
    Param("wrap", "bool", True, "dots wrap across the top/bottom edges (tiles along y)"),
]
_BY_NAME = {p.name: p for p in PARAMS}


def blue_noise_points(
    shape, *, n, rng=None, weights=None, relax_iterations=0, wrap=True
) -> np.ndarray:
    """Blue-noise points over an ``(H, W)`` pixel domain, in progressive order.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the domain ``[0, W) x [0, H)``.
    n : int
        Number of points.
    rng : None, int or numpy.random.Generator
        Randomness; same seed, same points.
    weights : (H, W) array, optional
        Non-negative density map; point density follows it. Points come from a
        uniform progressive set ``n / mean(weights / max)`` strong, thinned by
        rank, so the cost grows as the weights get peakier.
    relax_iterations : int
        Weighted Lloyd iterations (Secord 2002) applied after sampling.
    wrap : bool or (bool, bool)
        Periodic domain along (x, y).

    Returns
    -------
    ndarray, shape (n, 2), float64
        ``(x, y)`` pixel coordinates. Without relaxation every prefix
        ``points[:m]`` is itself a blue-noise set (density-adapted with weights).

    Examples
    --------
    >>> pts = blue_noise_points((64, 64), n=200, rng=0)
    >>> pts.shape
    (200, 2)
    >>> bool(normalized_min_distance(pts, (64, 64)) > 0.5)
    True
    """
    h, w = check_shape(shape)
    n = check_number(n, "n", low=1, integer=True)
    relax_iterations = check_number(relax_iterations, "relax_iterations", low=0, integer=True)
    gen = as_rng(rng)
    wraps = _check_wrap(wrap)
    if weights is None:
        if n > _MAX_POINTS:
            raise ParameterError(f"n: expected at most {_MAX_POINTS} points, got {n}")
        pts = progressive_points((w, h), n, gen, wrap=wraps)
        wts = None
    else:
        wts = np.asarray(weights, dtype=np.float64)
        if wts.shape != (h, w):
            raise ParameterError(f"weights: expected shape {(h, w)}, got {wts.shape}")
        if not np.all(np.isfinite(wts)) or wts.min() < 0 or wts.max() <= 0:
            raise ParameterError("weights: expected finite, non-negative values, not all zero")
        wn = wts / wts.max()
        total = math.ceil(1.15 * n / wn.mean())
        if total > _MAX_POINTS:
            raise ParameterError(
                f"weights: mean is {wn.mean():.3g} of the maximum, which needs {total} "
                f"candidate points for n={n} (limit {_MAX_POINTS}); flatten the weights"
            )
        cand = progressive_points((w, h), total, gen, wrap=wraps)
        wp = wn[
            np.clip(cand[:, 1].astype(np.int64), 0, h - 1),
            np.clip(cand[:, 0].astype(np.int64), 0, w - 1),
        ]
        # Rank i survives where i / total < weight: sort by that ratio, keep n.
        with np.errstate(divide="ignore"):
            key = np.where(wp > 0, (np.arange(total) + 0.5) / (total * wp), np.inf)
        order = np.argsort(key, kind="stable")[:n]
        if not np.isfinite(key[order[-1]]):
            raise ParameterError(f"weights: fewer than n={n} points land on non-zero weight")
        pts = cand[order]
    if relax_iterations:
        pts = lloyd_relax(pts, (h, w), weights=wts, iterations=relax_iterations, wrap=wraps)
    return pts


def _check_wrap(wrap) -> tuple[bool, bool]:
    if isinstance(wrap, bool | np.bool_):
        return bool(wrap), bool(wrap)
    if (
        isinstance(wrap, tuple | list)
        and len(wrap) == 2
        and all(isinstance(v, bool | np.bool_) for v in wrap)
    ):
        return bool(wrap[0]), bool(wrap[1])
    raise ParameterError(f"wrap: expected true/false or a (wrap_x, wrap_y) pair, got {wrap!r}")


def dot_count(shape, darkness: float, dot_radius: float) -> int:
    """Dots at full density: ``darkness`` nominal coverage of discs of ``dot_radius``."""
    h, w = shape
    return round(darkness * h * w / (math.pi * dot_radius**2))


def stipple_points(
    shape,
    *,
    darkness=0.6,
    dot_radius=1.25,
    relax_iterations=0,
    wrap=True,
    rng=None,
    progress=None,
) -> np.ndarray:
    """The dot centres :func:`stipple` draws, ``(N, 2)`` as ``(x, y)`` pixels.

    Same parameters and random stream as :func:`stipple`.

    Examples
    --------
    >>> pts = stipple_points((64, 128), rng=0)
    >>> bool((pts[:, 0] < 64).sum() > (pts[:, 0] >= 64).sum())
    True
    """
    h, w = check_shape(shape)
    darkness = _BY_NAME["darkness"].validate(darkness)
    dot_radius = _BY_NAME["dot_radius"].validate(dot_radius)
    relax_iterations = _BY_NAME["relax_iterations"].validate(relax_iterations)
    wrap = _BY_NAME["wrap"].validate(wrap)
    wraps = (False, wrap)
    n_full = dot_count((h, w), darkness, dot_radius)
    pts = progressive_points((w, h), n_full, as_rng(rng), wrap=wraps)
    density = _density(w)
    keep = np.arange(n_full) / n_full < density[_column(pts[:, 0], w)]
    pts = pts[keep]
    if relax_iterations:
        weights = np.broadcast_to(density[None, :], (h, w))
        pts = lloyd_relax(
            pts,
            (h, w),
            weights=weights,
            iterations=relax_iterations,
            wrap=wraps,
            progress=progress,
        )
    return pts


def _density(w: int) -> np.ndarray:
    """Fraction of the full dot density kept in each column: 1 - x."""
    return 1.0 - (np.linspace(0.0, 1.0, w) if w > 1 else np.zeros(1))


def _column(x: np.ndarray, w: int) -> np.ndarray:
    return np.clip(np.floor(x).astype(np.int64), 0, w - 1)


@register(
    "stipple",
    params=PARAMS,
    summary="blue-noise stippling, nested dots denser in the dark",
    category="stipple",
    figure="16",
)
def stipple(
    shape,
    *,
    darkness=0.6,
    dot_radius=1.25,
    ink=INK,
    paper=PAPER,
    paper_alpha=1.0,
    relax_iterations=0,
    detail_mode="transparent",
    detail_gamma=1.0,
    wrap=True,
    rng=None,
    progress=None,
) -> np.ndarray:
    """Stipple tone-detail texture: blue-noise dots, density rising toward x = 0.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)``.
    darkness : float
        Nominal ink coverage at x = 0: the dot count at full density is
        ``darkness * H * W / (pi * dot_radius**2)``. Overlap makes the real
        coverage somewhat lower; values above 1 pack dots into near-solid ink.
    dot_radius : float
        Dot radius in pixels at D = 1.
    ink, paper : colour
        sRGB colours of dots and paper (mixed in linear light).
    paper_alpha : float
        Alpha of bare paper; alpha is ``paper_alpha + (1 - paper_alpha) * ink``.
    relax_iterations : int
        Weighted Lloyd iterations (Secord 2002) on the dot positions.
    detail_mode : {'none', 'thin', 'fade', 'flatten', 'transparent'}
        What falling detail D does (module docstring); strength ``D ** detail_gamma``.
    detail_gamma : float
        Shapes the detail falloff.
    wrap : bool
        Dots wrap across the top and bottom edges (tileable along y).
    rng : None, int or numpy.random.Generator
        Randomness; the same seed gives the same bytes.
    progress : callable, optional
        ``progress(done, relax_iterations)`` after each relaxation iteration.

    Returns
    -------
    ndarray, shape (H, W, 4), float32
        sRGB colour, straight alpha.

    Examples
    --------
    >>> tex = stipple((64, 128), rng=1)
    >>> tex.shape, tex.dtype.name
    ((64, 128, 4), 'float32')
    >>> lum = tex[..., 0].mean(axis=0)
    >>> bool(lum[:32].mean() < lum[-32:].mean())
    True
    """
    h, w = check_shape(shape)
    p = {k: _BY_NAME[k].validate(v) for k, v in locals().items() if k in _BY_NAME}
    pts = stipple_points(
        (h, w),
        darkness=p["darkness"],
        dot_radius=p["dot_radius"],
        relax_iterations=p["relax_iterations"],
        wrap=p["wrap"],
        rng=rng,
        progress=progress,
    )
    s = detail_axis(h).astype(np.float64) ** p["detail_gamma"]
    mode = p["detail_mode"]
    wraps = (False, p["wrap"])
    row_scale = s if mode == "thin" else None
    logt = discs_log_transmission(
        (h, w), pts[:, 0], pts[:, 1], p["dot_radius"], row_scale=row_scale, wrap=wraps
    )
    cov = 1.0 - np.exp(logt)
    if mode == "fade":
        cov = cov * s[:, None]
    elif mode == "flatten":
        # The tone a viewer sees at the dot scale: column means smoothed over
        # the full-density dot spacing (the mean of the darkest columns).
        spacing = hex_spacing(h * w, dot_count((h, w), p["darkness"], p["dot_radius"]))
        flat = gaussian_filter1d(cov.mean(axis=0), sigma=max(spacing, 1.0), mode="nearest")
        cov = s[:, None] * cov + (1.0 - s[:, None]) * flat[None, :]
    alpha_rows = s if mode == "transparent" else None
    return shade_coverage(cov, p["ink"], p["paper"], p["paper_alpha"], alpha_rows)
