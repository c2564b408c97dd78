"""Stippling: blue-noise dots whose density follows darkness along the tone axis.

One progressive blue-noise point set covers the texture (see
:mod:`tonekit.generators._bluenoise`): its points are ranked so that every prefix is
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
multiplies alpha by s (Fig. 16: far parts transparent), ``drop`` keeps the
first-ranked fraction s of the dots (each one still ink: the tone fades to
paper by density, and the dots left are blue noise), ``none`` nothing.
With ``wrap=True`` dots wrap around the top and bottom edges, so the texture
tiles along y; the tone axis is never wrapped (x = 0 and x = 1 differ).

:func:`stipple_tam` cuts one progressive blue-noise set on the torus into the
nested levels of a tonal art map, ``(L, H, W, 4)``, level 0 the lightest,
tileable in both axes, with drawn mip levels (fewer dots of the same radius
in texels); see :mod:`tonekit.generators.tam`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import gaussian_filter1d

from . import _tam
from . import tam as _public_tam
from ._bluenoise import (
    centroidal_energy,
    hex_spacing,
    lloyd_relax,
    normalized_min_distance,
    progressive_points,
    radial_power_spectrum,
    relax_sites,
)
from ._ink import (  # noqa: F401  (DETAIL_MODES: public)
    DETAIL_MODES,
    INK,
    PAPER,
    STIPPLE_DETAIL_MODES,
    ink_params,
)
from ._registry import Param, check_values, defaults_from, register, register_tam
from ._strokes import discs_log_transmission, shade_coverage
from ._texture import detail_axis
from ._validate import ParameterError, as_rng, check_number, check_shape

__all__ = [
    "blue_noise_points",
    "centroidal_energy",
    "lloyd_relax",
    "normalized_min_distance",
    "radial_power_spectrum",
    "stipple",
    "stipple_tam",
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
    *ink_params("dot", modes=STIPPLE_DETAIL_MODES),
    Param("wrap", "bool", True, "dots wrap across the top/bottom edges (tiles along y)"),
]
_BY_NAME = {p.name: p for p in PARAMS}


@defaults_from(PARAMS)
def blue_noise_points(shape, *, n, rng=None, weights=None, relax_iterations, wrap) -> np.ndarray:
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


@defaults_from(PARAMS)
def stipple_points(
    shape,
    *,
    darkness,
    dot_radius,
    relax_iterations,
    wrap,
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
    p = check_values(
        PARAMS,
        dict(
            darkness=darkness, dot_radius=dot_radius, relax_iterations=relax_iterations, wrap=wrap
        ),
    )
    darkness, dot_radius, wrap = p["darkness"], p["dot_radius"], p["wrap"]
    relax_iterations = p["relax_iterations"]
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
    darkness,
    dot_radius,
    ink,
    paper,
    paper_alpha,
    relax_iterations,
    detail_mode,
    detail_gamma,
    wrap,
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
    detail_mode : {'none', 'thin', 'fade', 'flatten', 'transparent', 'drop'}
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
    p = check_values(PARAMS, {k: v for k, v in locals().items() if k in _BY_NAME})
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
    if mode == "drop":  # a dot of rank i (of n) stays where i / n < s at its own row
        rows = np.clip(np.floor(pts[:, 1]).astype(np.int64), 0, h - 1)
        pts = pts[np.arange(len(pts)) < s[rows] * len(pts)]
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


# --- tonal art map: L nested blue-noise stipple levels x drawn mip levels ----------------

TAM_PARAMS = [
    Param(
        "darkness",
        "float",
        0.7,
        "ink coverage of the darkest TAM level",
        low=0.0,
        high=0.9,
    ),
    _BY_NAME["dot_radius"],
    Param(
        "relax_iterations",
        "int",
        0,
        "Lloyd iterations per level (the lighter levels' dots stay put)",
        low=0,
        high=200,
    ),
    *ink_params("dot", modes=STIPPLE_DETAIL_MODES),
]
_TAM_BY_NAME = {p.name: p for p in TAM_PARAMS}
#: Bounds on the rounds of "add dots, relax them" per TAM level.
_TAM_ROUNDS = 4
#: Ranked points made for a stipple TAM, over what random overlap would need
#: for the darkest level (blue noise overlaps less: 0.55-0.85 of it is used).
_FIRST_GUESS = 0.9


class StipplePlan:
    """The dots of a stipple TAM, drawable at any of its mip levels.

    ``points`` are ``(x, y)`` in texels of mip 0, in rank order; level ``l``
    at mip ``m`` shows the first ``counts[m, l]`` of them at ``1 / 2**m`` of
    their position and the same radius in texels. Counts never fall with
    the level (nested in tone) nor with the mip (a dot of mip ``m + 1`` is
    also at mip ``m``).
    """

    def __init__(self, shapes, points: np.ndarray, counts: np.ndarray, radius: float):
        self.shapes = shapes
        self.points = points
        self.counts = counts
        self.levels = counts.shape[1]
        self.radius = radius

    def coverage(self, mip: int, scale: float = 1.0, keep: float = 1.0) -> np.ndarray:
        """``(L, h, w)`` ink coverage of every level at ``mip``; radii times ``scale``;
        each level keeps the first-ranked ``keep`` of its dots (the ``drop`` detail mode:
        still nested, since every level's dots are a rank prefix of the next one's)."""
        h, w = self.shapes[mip]
        f = float(2**mip)
        logt = np.zeros((self.levels, h, w))
        r = self.radius * scale
        c = np.round(self.counts[mip] * float(keep)).astype(np.int64)
        if r > 0.0:
            for lvl in range(1, self.levels):
                q = self.points[c[lvl - 1] : c[lvl]] / f
                logt[lvl] = discs_log_transmission((h, w), q[:, 0], q[:, 1], r)
        return 1.0 - np.exp(np.cumsum(logt, axis=0))


def _dots_needed(area: float, cov: float, target: float, radius: float) -> float:
    """Dots of ``radius`` that take random-overlap coverage from ``cov`` to ``target``."""
    return area * math.log((1.0 - cov) / (1.0 - target)) / (math.pi * radius * radius)


def _fill(logt, pts, start, target, radius, f=1.0):
    """Add dots ``pts[start:]`` in rank order until coverage reaches ``target``.

    Returns ``(end, logt)``: dots ``start:end`` drawn into ``logt`` (log
    transmission). Steps of half the estimated need, so the overshoot is
    about one dot. ``end == len(pts)`` with the target unmet means too few.
    """
    h, w = logt.shape
    area = float(h * w)
    end = start
    cov = 1.0 - float(np.exp(logt).mean())
    while cov < target and end < len(pts):
        k = int(
            np.clip(math.ceil(0.5 * _dots_needed(area, cov, target, radius)), 1, len(pts) - end)
        )
        q = pts[end : end + k] / f
        logt = logt + discs_log_transmission((h, w), q[:, 0], q[:, 1], radius)
        end += k
        cov = 1.0 - float(np.exp(logt).mean())
    return end, logt, cov >= target


def _place_stipple_tam(shape, levels: int, p: dict, rng: np.random.Generator) -> StipplePlan:
    h, w = shape
    radius = p["dot_radius"]
    shapes = _tam.mip_shapes(shape)
    targets = _tam.level_targets(levels, p["darkness"])
    seed = int(rng.integers(2**63))
    # Enough ranked points for the darkest level at mip 0 (random overlap
    # overestimates what blue noise needs); more on the rare shortfall.
    n = math.ceil(_FIRST_GUESS * _dots_needed(h * w, 0.0, targets[-1], radius)) + 16
    for _ in range(8):
        plan = _try_stipple_tam(shapes, n, targets, radius, p, np.random.default_rng(seed))
        if plan is not None:
            return plan
        n = math.ceil(1.5 * n)
    raise ParameterError(  # pragma: no cover - the dots always suffice in practice
        f"darkness: could not reach {targets[-1]:g} with dots of radius {radius:g}"
    )


def _trim(logt, pts, start: int, end: int, target: float, radius: float):
    """Fewest of the dots ``start:end`` (a rank prefix) that keep coverage >= ``target``."""
    shape = logt.shape

    def drawn(e):
        return logt + _discs(shape, pts[start:e], radius)

    lo, hi = start, end  # coverage at hi is known to reach the target
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if 1.0 - float(np.exp(drawn(mid)).mean()) >= target:
            hi = mid
        else:
            lo = mid
    return hi, drawn(hi)


def _discs(shape, pts: np.ndarray, radius: float, f: float = 1.0) -> np.ndarray:
    q = pts / f
    return discs_log_transmission(shape, q[:, 0], q[:, 1], radius)


#: Pixels per dot the TAM's relaxation works at: Lloyd on a pixel grid needs
#: cells of many pixels, so a dense level is relaxed on a finer grid.
_RELAX_PIXELS_PER_DOT = 32
_RELAX_MAX_SUPERSAMPLE = 8


def _relax_level(pts: np.ndarray, start: int, shape, iterations: int) -> np.ndarray:
    """Relax dots ``start:`` among the fixed ``:start`` on the torus; returns the moved ones.

    Lloyd on a grid fine enough for cells of many pixels (a dense level on a
    supersampled grid), so the centroids are not stuck to whole texels.
    """
    h, w = shape
    per_dot = h * w / max(len(pts), 1)
    f = int(
        np.clip(math.ceil(math.sqrt(_RELAX_PIXELS_PER_DOT / per_dot)), 1, _RELAX_MAX_SUPERSAMPLE)
    )
    movable = np.arange(len(pts)) >= start
    out = relax_sites(pts * f, (h * f, w * f), iterations=iterations, wrap=True, movable=movable)
    return out[start:] / f


def _try_stipple_tam(shapes, n, targets, radius, p, rng) -> StipplePlan | None:
    """Rank ``n`` blue-noise points, fix each level's dots; None if they run out."""
    h, w = shapes[0]
    levels = len(targets)
    pts = progressive_points((w, h), n, rng, wrap=(True, True))
    counts = np.zeros((len(shapes), levels), dtype=np.int64)
    # Mip 0 fixes the dots: level by level, add dots until the level's tone
    # is reached and relax them among the fixed dots of the lighter levels.
    # Relaxed dots overlap less (more ink), so drop the last-ranked surplus
    # and relax the rest again, or add dots if it fell short, a few rounds.
    logt = np.zeros((h, w))
    for lvl in range(1, levels):
        start = end = int(counts[0, lvl - 1])
        cur = logt
        for _ in range(_TAM_ROUNDS):
            end, cur, ok = _fill(cur, pts, end, targets[lvl], radius)
            if not ok:
                return None
            end, cur = _trim(logt, pts, start, end, targets[lvl], radius)
            if not p["relax_iterations"]:
                break
            pts[start:end] = _relax_level(pts[:end], start, (h, w), p["relax_iterations"])
            cur = logt + _discs((h, w), pts[start:end], radius)
            if 1.0 - float(np.exp(cur).mean()) >= targets[lvl]:
                fewer, cur = _trim(logt, pts, start, end, targets[lvl], radius)
                if fewer == end:
                    break
                end = fewer
        counts[0, lvl] = end
        logt = cur
    # Coarser mips take rank prefixes of the same dots (at most the finer
    # mip's): fewer dots of the same radius in texels.
    for m in range(1, len(shapes)):
        f = float(2**m)
        logt = np.zeros(shapes[m])
        for lvl in range(1, levels):
            end, logt, _ = _fill(
                logt, pts[: counts[m - 1, lvl]], int(counts[m, lvl - 1]), targets[lvl], radius, f
            )
            counts[m, lvl] = end
    return StipplePlan(shapes, pts[: counts[0, -1]].copy(), counts, radius)


@register_tam(
    "stipple",
    params=TAM_PARAMS,
    summary="nested blue-noise dot levels, relaxed level by level, drawn per mip level",
)
def _stipple_tam_plan(
    shape,
    *,
    levels,
    darkness,
    dot_radius,
    relax_iterations,
    ink,
    paper,
    paper_alpha,
    detail_mode,
    detail_gamma,
    rng=None,
) -> StipplePlan:
    """Place the dots of a stipple TAM (the registry's builder; see :func:`stipple_tam`)."""
    p = {"dot_radius": dot_radius, "darkness": darkness, "relax_iterations": relax_iterations}
    return _place_stipple_tam(
        _tam.check_tam_shape(shape), _tam.check_levels(levels), p, as_rng(rng)
    )


@defaults_from((_tam.TAM_LEVELS, *TAM_PARAMS, _tam.TAM_DETAIL))
def stipple_tam(
    shape,
    *,
    levels,
    darkness,
    dot_radius,
    relax_iterations,
    ink,
    paper,
    paper_alpha,
    detail_mode,
    detail_gamma,
    detail,
    rng=None,
) -> np.ndarray:
    """Stipple tonal art map: ``levels`` nested, tileable blue-noise dot images.

    One progressive blue-noise point set on the torus (every prefix is blue
    noise) is cut into levels: level ``k`` shows the first dots until its ink
    coverage reaches ``darkness * k / (levels - 1)`` (level 0 is bare
    paper), so every dot of a level is in all darker ones, at the same
    place. With ``relax_iterations`` > 0 each level's new dots get that many
    Lloyd (Secord 2002) iterations while the lighter levels' dots stay put,
    so nesting stays exact: the lightest levels become markedly more even
    (low-frequency power about a quarter of the unrelaxed one); the darker
    ones, hemmed in by the fixed dots, stay about as blue as the progressive
    ranking makes them. Dots wrap around both edges, so every level tiles.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of each level, at least 8 a side. Even sides that halve
        down to 16 give the art map its mip levels
        (:func:`tonekit.generators.make_art_maps`).
    levels : int
        Number of tone levels ``L`` (:data:`tonekit.generators.tam.TAM_LEVELS`), lightest first.
    darkness : float
        Ink coverage of the darkest level (at most 0.9).
    dot_radius : float
        Dot radius in texels, the same at every mip level.
    relax_iterations : int
        Lloyd iterations per level (and per round of added or dropped dots:
        relaxed dots overlap less, so the count is adjusted and relaxed again).
    ink, paper : colour
        sRGB colours of dots and paper (mixed in linear light).
    paper_alpha : float
        Alpha of bare paper; alpha is ``paper_alpha + (1 - paper_alpha) * ink``.
    detail_mode : {'none', 'thin', 'fade', 'flatten', 'transparent', 'drop'}
        What falling detail does to the dots, with strength
        ``s = detail ** detail_gamma``: ``thin`` shrinks their radius by
        ``s``, ``fade`` scales the ink by ``s``, ``flatten`` blends each level
        into its flat mean tone, ``transparent`` multiplies alpha by ``s``,
        ``drop`` keeps the first-ranked ``s`` of each level's dots (ink dots,
        fewer: the tone fades to paper by density).
    detail_gamma : float
        Shapes the detail falloff.
    detail : float
        The detail value D the TAM is drawn at, 1 (full detail) to 0.
    rng : None, int or numpy.random.Generator
        Randomness; the same seed gives the same bytes.

    Returns
    -------
    ndarray, shape (levels, H, W, 4), float32
        sRGB colour, straight alpha, level 0 the lightest.

    Examples
    --------
    >>> tam = stipple_tam((64, 64), levels=4, rng=0)
    >>> tam.shape, tam.dtype.name
    ((4, 64, 64, 4), 'float32')
    >>> ink = tam[..., 0] < 0.5
    >>> bool((ink[:-1] <= ink[1:]).all())  # nested: ink stays ink in darker levels
    True
    """
    params = {k: v for k, v in locals().items() if k in _TAM_BY_NAME}
    return _public_tam.make_tam("stipple", shape, levels=levels, detail=detail, rng=rng, **params)
