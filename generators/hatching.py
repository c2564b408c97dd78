"""Hatching: a tonal art map (Praun et al. 2001) laid out along the tone axis.

The texture is ``levels`` tone strips side by side, darkest at x = 0, blank
paper in the last strip (x = 1). Every strip shows *the same periodic patch*
of hatching, ``W // levels`` pixels wide and ``H`` tall, with a different
stroke set:

* **Nesting.** Levels are built from light to dark; each darker level keeps
  every stroke of the lighter one and adds strokes until its ink coverage
  reaches its target (linear in the level's tone). A stroke is therefore at
  the same place in every level that has it, pixel for pixel, so when a
  renderer looks x up per pixel the hatching stays continuous across tone
  boundaries and only its density changes.
* **Continuity.** Because the patch is periodic with the strip width, the
  last column of strip k runs on into the first column of strip k+1: strokes
  common to both cross the boundary unbroken. With ``wrap=True`` every strip
  tiles by itself along x, and the whole texture along y.
* **Stroke choice.** Stroke centres march along x by the golden ratio (one
  Kronecker sequence per direction), so every run of strokes spreads evenly
  over the columns; of a few candidates per stroke (different y) the one over
  the most paper wins (Praun's criterion, simplified, plus a column term).
* **Cross-hatching.** Levels whose tone is below ``cross_threshold`` add
  strokes at ``angle + cross_angle`` until both directions have as many
  strokes, then alternate.
* **Tone calibration.** Random placement leaves the columns of one strip a
  little uneven. Each column's ink density is scaled (its log transmission
  times a factor in [1/4, 4], found by bisection) to its strip's mean, then a
  final guard lightens any column darker than one to its left, so the column
  mean luminance is non-decreasing in x (ink darker than paper, up to float32
  rounding). Calibration changes how dark a stroke is, never where it is.

Along the detail axis (row 0 = D = 1) ``detail_mode`` picks what abstraction
does, with strength ``s = D ** detail_gamma``: ``thin`` scales stroke width by
s, ``fade`` scales ink by s (paper at D = 0), ``flatten`` blends strokes into
the strip's flat tone (a cel ramp at D = 0), ``transparent`` multiplies alpha
by s (Fig. 17: far parts transparent), ``none`` leaves every row alike.

:func:`hatching_tam` makes the same kind of strokes as a tonal art map for
pattern-space shading, ``(L, H, W, 4)``, level 0 the lightest, tileable in
both axes, placed together with its drawn mip levels (Praun et al.: strokes
keep their width in texels at every mip); see :mod:`tonekit.generators.tam`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.ndimage import gaussian_filter

from . import _tam
from . import tam as _public_tam
from ._ink import DETAIL_MODES, INK, PAPER, ink_params  # noqa: F401  (DETAIL_MODES: public)
from ._registry import Param, check_values, defaults_from, register, register_tam
from ._strokes import sample_periodic, segments_log_transmission, shade_coverage
from ._texture import detail_axis
from ._validate import ParameterError, as_rng, check_shape

#: Random candidates per placed stroke (Praun et al. use a handful as well).
_CANDIDATES = 6
#: Most strokes placed against the same coverage estimate before it is refreshed.
_MAX_BATCH = 32
#: Relative spread of stroke length (uniform, +-).
_LENGTH_JITTER = 0.25
#: Samples along a candidate stroke when scoring how much paper it covers.
_SCORE_SAMPLES = 9
#: Fractional golden ratio: step of the stroke centres' x sequence.
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
#: Half-width in pixels of the x jitter between a stroke's candidates.
_X_JITTER = 1.0
#: Weight of "crosses columns with much paper left" in a candidate's score.
_COLUMN_WEIGHT = 1.0
#: Bounds of the per-column calibration factor on ink density.
_CAL_BOUNDS = (0.25, 4.0)

PARAMS = [
    Param("width", "float", 1.5, "stroke width in pixels", low=0.25, high=32.0),
    Param(
        "length", "float", 32.0, "stroke length in pixels (+-25% per stroke)", low=2.0, high=4096.0
    ),
    Param(
        "angle",
        "float",
        45.0,
        "hatch direction in degrees, counter-clockwise from +x",
        low=-360.0,
        high=360.0,
    ),
    Param(
        "angle_jitter",
        "float",
        6.0,
        "standard deviation of each stroke's angle, degrees",
        low=0.0,
        high=90.0,
    ),
    Param(
        "cross_angle",
        "float",
        90.0,
        "cross-hatch direction relative to angle, degrees",
        low=-180.0,
        high=180.0,
    ),
    Param(
        "cross_threshold",
        "float",
        0.5,
        "levels with tone below this get cross-hatching (0: none)",
        low=0.0,
        high=1.0,
    ),
    # The tone levels of the art map laid out along x: the TAM's level count and its range.
    replace(
        _tam.TAM_LEVELS, default=8, doc="number of tone levels (strips); the last is blank paper"
    ),
    Param(
        "darkness", "float", 0.85, "ink coverage of the darkest level (x = 0)", low=0.0, high=0.98
    ),
    Param("taper", "float", 0.6, "how much strokes narrow toward their ends", low=0.0, high=1.0),
    *ink_params("stroke"),
    Param("wrap", "bool", True, "strokes wrap: each strip tiles along x, the texture along y"),
]
_BY_NAME = {p.name: p for p in PARAMS}
_LAYOUT = (
    "width",
    "length",
    "angle",
    "angle_jitter",
    "cross_angle",
    "cross_threshold",
    "levels",
    "darkness",
    "taper",
    "wrap",
)


def _checked(values: dict) -> dict:
    """Validate keyword values with the registry's own Param definitions."""
    return check_values(PARAMS, values)


def _strip_width(w: int, levels: int) -> int:
    if levels > w:
        raise ParameterError(
            f"levels: expected at most the texture width ({w}) so each strip has a column, "
            f"got {levels}"
        )
    return w // levels


def _build(h: int, pw: int, p: dict, rng: np.random.Generator) -> tuple[list[dict], np.ndarray]:
    """Place the strokes of every level; return them and each level's log transmission.

    ``logt[b]`` holds only the strokes *born* at level b; level k shows all
    strokes born at levels >= k.
    """
    n_levels = p["levels"]
    wrap = (p["wrap"], p["wrap"])
    area = float(h * pw)
    targets = p["darkness"] * (n_levels - 1 - np.arange(n_levels)) / (n_levels - 1)
    th0 = math.radians(p["angle"])
    thc = math.radians(p["cross_angle"])
    jit = math.radians(p["angle_jitter"])
    # Mean ink of one stroke: the taper profile 1 - t s^2 averages to 1 - t/3.
    stroke_area = p["length"] * p["width"] * (1.0 - p["taper"] / 3.0)
    logt = np.zeros((n_levels, h, pw))
    cum = np.zeros((h, pw))  # log transmission of all strokes placed so far
    strokes: list[dict] = [_empty_strokes() for _ in range(n_levels)]
    n_main = n_cross = 0
    t_samples = np.linspace(-1.0, 1.0, _SCORE_SAMPLES)
    x0 = rng.random(2)  # Kronecker sequence offsets: main, cross
    for b in range(n_levels - 2, -1, -1):
        crossing = b / (n_levels - 1) < p["cross_threshold"]
        paper = np.exp(cum)  # transmission of all strokes so far
        cov = 1.0 - float(paper.mean())
        placed = []
        while cov < targets[b]:
            need = area / stroke_area * math.log((1.0 - cov) / (1.0 - targets[b]))
            nb = int(np.clip(math.ceil(0.5 * need), 1, _MAX_BATCH))
            is_cross = np.zeros(nb, dtype=bool)
            if crossing:
                # Catch the cross direction up with the main one, then alternate.
                lead = int(np.clip(n_main - n_cross, 0, nb))
                is_cross[:lead] = True
                is_cross[lead:] = (np.arange(nb - lead) % 2) == 0
            base = np.where(is_cross, th0 + thc, th0)
            shape_k = (nb, _CANDIDATES)
            # Centres march along x by the golden ratio (a Kronecker sequence
            # per direction), so every run of strokes spreads evenly over the
            # columns; the candidates differ in y and in a little x jitter.
            idx = np.where(
                is_cross, n_cross + np.cumsum(is_cross) - 1, n_main + np.cumsum(~is_cross) - 1
            )
            slot = np.mod(x0[is_cross.astype(np.int64)] + idx * _GOLDEN, 1.0) * pw
            cx = slot[:, None] + rng.uniform(-_X_JITTER, _X_JITTER, shape_k)
            cy = rng.random(shape_k) * h
            th = base[:, None] + jit * rng.standard_normal(shape_k)
            ln = p["length"] * (1.0 + _LENGTH_JITTER * (2.0 * rng.random(shape_k) - 1.0))
            # Score: mean paper (transmission) under the candidate's centre line.
            s = 0.5 * ln[..., None] * t_samples
            sx = cx[..., None] + s * np.cos(th)[..., None]
            sy = cy[..., None] - s * np.sin(th)[..., None]
            col_paper = np.broadcast_to(paper.mean(axis=0, keepdims=True), paper.shape)
            score = sample_periodic(paper, sx, sy, wrap).mean(axis=-1)
            score += _COLUMN_WEIGHT * sample_periodic(col_paper, sx, sy, wrap).mean(axis=-1)
            pick = np.argmax(score, axis=1)
            sel = np.arange(nb), pick
            batch = {
                "cx": cx[sel],
                "cy": cy[sel],
                "theta": th[sel],
                "length": ln[sel],
                "cross": is_cross,
            }
            add = _raster(h, pw, batch, p, None)
            cum += add
            logt[b] += add
            placed.append(batch)
            n_cross += int(is_cross.sum())
            n_main += int(nb - is_cross.sum())
            paper = np.exp(cum)
            cov = 1.0 - float(paper.mean())
        if placed:
            strokes[b] = {k: np.concatenate([q[k] for q in placed]) for k in placed[0]}
    return strokes, logt


def _empty_strokes() -> dict:
    e = np.zeros(0)
    return {"cx": e, "cy": e, "theta": e, "length": e, "cross": np.zeros(0, dtype=bool)}


def _raster(h: int, pw: int, st: dict, p: dict, row_scale) -> np.ndarray:
    """Log transmission of a stroke set, in chunks to bound the patch memory."""
    out = np.zeros((h, pw))
    n = len(st["cx"])
    for i in range(0, n, 256):
        j = slice(i, i + 256)
        out += segments_log_transmission(
            (h, pw),
            st["cx"][j],
            st["cy"][j],
            st["theta"][j],
            st["length"][j],
            np.full(len(st["cx"][j]), p["width"]),
            taper=p["taper"],
            row_scale=row_scale,
            wrap=(p["wrap"], p["wrap"]),
        )
    return out


def _level_stack(logt: np.ndarray) -> np.ndarray:
    """Log transmission of each level: the sum over levels born at it or lighter."""
    return np.cumsum(logt[::-1], axis=0)[::-1]


@defaults_from(PARAMS)
def hatching_levels(
    shape,
    *,
    width,
    length,
    angle,
    angle_jitter,
    cross_angle,
    cross_threshold,
    levels,
    darkness,
    taper,
    wrap,
    rng=None,
) -> np.ndarray:
    """The raw tonal art map: one ink-coverage image per tone level.

    Same parameters, strokes and random stream as :func:`hatching` (colours and
    the detail axis do not apply), before tone calibration. Level 0 is the
    darkest; every level's coverage is pixelwise >= that of the next lighter
    one, because it holds a superset of its strokes.

    Returns
    -------
    ndarray, shape (levels, H, W // levels), float32 in [0, 1]

    Examples
    --------
    >>> tam = hatching_levels((64, 128), levels=4, rng=0)
    >>> tam.shape
    (4, 64, 32)
    >>> bool((tam[:-1] >= tam[1:]).all())
    True
    """
    h, w = check_shape(shape)
    p = _checked({k: v for k, v in locals().items() if k in _LAYOUT})
    pw = _strip_width(w, p["levels"])
    _, logt = _build(h, pw, p, as_rng(rng))
    return (1.0 - np.exp(_level_stack(logt))).astype(np.float32)


@defaults_from(PARAMS)
def hatching_strokes(
    shape,
    *,
    width,
    length,
    angle,
    angle_jitter,
    cross_angle,
    cross_threshold,
    levels,
    darkness,
    taper,
    wrap,
    rng=None,
) -> dict[str, np.ndarray]:
    """The strokes of the tonal art map, as arrays (for vector export or timing).

    Same parameters and random stream as :func:`hatching`. Coordinates are
    pixels inside one strip patch (``W // levels`` by ``H``); ``theta`` is in
    radians, counter-clockwise on screen; ``level`` is the level that adds the
    stroke (it is drawn in that level and every darker one, i.e. in strips
    ``0 .. level``); ``cross`` marks cross-hatching strokes.

    Examples
    --------
    >>> st = hatching_strokes((64, 128), levels=4, rng=0)
    >>> sorted(st)
    ['cross', 'cx', 'cy', 'length', 'level', 'theta', 'width']
    >>> bool(st["level"].max() <= 2)
    True
    """
    h, w = check_shape(shape)
    p = _checked({k: v for k, v in locals().items() if k in _LAYOUT})
    pw = _strip_width(w, p["levels"])
    strokes, _ = _build(h, pw, p, as_rng(rng))
    out = {k: np.concatenate([st[k] for st in strokes]) for k in strokes[0]}
    out["level"] = np.concatenate([np.full(len(st["cx"]), b) for b, st in enumerate(strokes)])
    out["width"] = np.full(len(out["cx"]), p["width"])
    return out


def _calibrate(
    logt: np.ndarray, rows: np.ndarray, offset: np.ndarray, strips: list[slice]
) -> np.ndarray:
    """Per-column ink factor g evening out the columns of each strip.

    Coverage is modelled as ``rows * (1 - exp(g * logT)) + offset`` (rows: a
    per-row weight, offset: a per-pixel constant), which covers every detail
    mode. Each column's g is bisected so its mean matches the mean of its
    strip at g = 1; g stays within ``_CAL_BOUNDS`` (the guard does the rest).
    """
    w = logt.shape[1]
    base = rows[:, None] * (1.0 - np.exp(logt)) + offset
    target = np.zeros(w)
    for cols in strips:
        target[cols] = base[:, cols].mean()
    lo = np.full(w, math.log(_CAL_BOUNDS[0]))
    hi = np.full(w, math.log(_CAL_BOUNDS[1]))
    off_mean = offset.mean(axis=0)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        cov = (rows[:, None] * (1.0 - np.exp(np.exp(mid)[None, :] * logt))).mean(axis=0)
        low = cov + off_mean < target
        lo = np.where(low, mid, lo)
        hi = np.where(low, hi, mid)
    g = np.exp(0.5 * (lo + hi))
    g[~(logt < 0).any(axis=0)] = 1.0  # blank columns: nothing to scale
    return g


def _side_by_side(stack: np.ndarray, w: int) -> np.ndarray:
    """Lay level images (L, H, pw) side by side into (H, W); the last strip stays paper."""
    n_levels, h, pw = stack.shape
    out = np.zeros((h, w))
    for k in range(n_levels - 1):
        out[:, k * pw : (k + 1) * pw] = stack[k]
    return out


def _strips(w: int, pw: int, n_levels: int) -> list[slice]:
    """Column slices of the tone strips; the last (paper) takes the remainder."""
    return [slice(k * pw, (k + 1) * pw) for k in range(n_levels - 1)] + [
        slice((n_levels - 1) * pw, w)
    ]


def _monotone_guard(cov: np.ndarray) -> np.ndarray:
    """Scale down columns whose mean coverage exceeds any column to their left."""
    m = cov.mean(axis=0)
    lim = np.minimum.accumulate(m)
    gain = np.ones_like(m)
    np.divide(lim, m, out=gain, where=m > 0)
    return cov * np.minimum(gain, 1.0)[None, :]


@register(
    "hatching",
    params=PARAMS,
    summary="tonal art map: nested hatching, cross-hatched in the dark",
    category="hatching",
    figure="17",
)
def hatching(
    shape,
    *,
    width,
    length,
    angle,
    angle_jitter,
    cross_angle,
    cross_threshold,
    levels,
    darkness,
    taper,
    ink,
    paper,
    paper_alpha,
    detail_mode,
    detail_gamma,
    wrap,
    rng=None,
) -> np.ndarray:
    """Hatching tone-detail texture: a nested tonal art map along x.

    See the module docstring for the layout. Strokes are antialiased
    analytically (box-filter overlap across the stroke, round caps); ink and
    paper mix in linear light.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)``; each of the ``levels`` strips is ``W // levels`` wide (the
        last, blank strip takes the remainder).
    width, length : float
        Stroke width and length in pixels.
    angle, angle_jitter, cross_angle : float
        Hatch direction (degrees, counter-clockwise on screen), its random
        spread, and the cross-hatch direction relative to it.
    cross_threshold : float
        Levels whose tone ``k / (levels - 1)`` is below this are cross-hatched.
    levels : int
        Number of tone levels; level k's target coverage is
        ``darkness * (1 - k / (levels - 1))``.
    darkness : float
        Ink coverage at x = 0.
    taper : float
        Narrowing of stroke ends, 0 (none) to 1 (pointed).
    ink, paper : colour
        sRGB colours of strokes and paper.
    paper_alpha : float
        Alpha of bare paper; alpha is ``paper_alpha + (1 - paper_alpha) * ink``.
    detail_mode : {'none', 'thin', 'fade', 'flatten', 'transparent'}
        What falling detail D does (module docstring); strength ``D ** detail_gamma``.
    detail_gamma : float
        Shapes the detail falloff.
    wrap : bool
        Strokes wrap around the strip patch (tileable); False clips them.
    rng : None, int or numpy.random.Generator
        Randomness; the same seed gives the same bytes.

    Returns
    -------
    ndarray, shape (H, W, 4), float32
        sRGB colour, straight alpha.

    Examples
    --------
    >>> tex = hatching((64, 256), levels=4, rng=1)
    >>> tex.shape, tex.dtype.name
    ((64, 256, 4), 'float32')
    >>> col = tex[..., 0].mean(axis=0)
    >>> bool(col[0] < col[-1])
    True
    """
    h, w = check_shape(shape)
    p = _checked({k: v for k, v in locals().items() if k in _BY_NAME})
    pw = _strip_width(w, p["levels"])
    n_levels = p["levels"]
    strokes, logt = _build(h, pw, p, as_rng(rng))
    stack = _level_stack(logt)  # (L, h, pw) log transmission per level

    strips = _strips(w, pw, n_levels)
    s = detail_axis(h).astype(np.float64) ** p["detail_gamma"]
    mode = p["detail_mode"]
    if mode == "thin":
        thin = np.zeros_like(logt)
        for lvl in range(n_levels - 1):
            thin[lvl] = _raster(h, pw, strokes[lvl], p, s)
        logt_tex = _side_by_side(_level_stack(thin), w)
    else:
        logt_tex = _side_by_side(stack, w)
    rows = s if mode in ("fade", "flatten") else np.ones(h)
    offset = np.zeros((h, w))
    if mode == "flatten":
        # The flat tone of each strip: its mean coverage at full detail.
        full = 1.0 - np.exp(_side_by_side(stack, w))
        flat = np.zeros(w)
        for cols in strips:
            flat[cols] = full[:, cols].mean()
        offset = (1.0 - s[:, None]) * flat[None, :]
    g = _calibrate(logt_tex, rows, offset, strips)
    cov = rows[:, None] * (1.0 - np.exp(g[None, :] * logt_tex)) + offset
    cov = _monotone_guard(cov)
    alpha_rows = s if mode == "transparent" else None
    return shade_coverage(cov, p["ink"], p["paper"], p["paper_alpha"], alpha_rows)


# --- tonal art map (Praun et al. 2001): L tone levels x drawn mip levels ------------------

#: The TAM's parameters: the tone texture's, less the strip count and wrap (a TAM
#: always tiles; its level count is make_tam's ``levels``).
TAM_PARAMS = [
    _BY_NAME[k]
    for k in (
        "width",
        "length",
        "angle",
        "angle_jitter",
        "cross_angle",
        "cross_threshold",
        "darkness",
        "taper",
        "ink",
        "paper",
        "paper_alpha",
        "detail_mode",
        "detail_gamma",
    )
]
_TAM_BY_NAME = {p.name: p for p in TAM_PARAMS}
#: Random candidates per TAM stroke, and the least blur of the paper they are judged on.
_TAM_CANDIDATES = 8
_TAM_MIN_SIGMA = 1.0
_TAM_LAYOUT = tuple(k for k in _LAYOUT if k not in ("levels", "wrap"))


class HatchingPlan:
    """The placed strokes of a hatching TAM, drawable at any of its mip levels.

    ``strokes`` holds arrays ``cx, cy, theta, length`` (pixels of mip 0),
    ``cross`` and the ``level`` and ``mip`` at which each stroke was added:
    a stroke is drawn in level ``l`` at mip ``m`` iff ``level <= l`` and
    ``mip >= m`` (nested in tone, and coarse strokes stay in the finer mips).
    At mip ``m`` a stroke is drawn at ``1 / 2**m`` of its position and
    length but at the same width in texels.
    """

    def __init__(self, shapes, levels: int, strokes: dict, width: float, taper: float):
        self.shapes = shapes
        self.levels = levels
        self.strokes = strokes
        self.width = width
        self.taper = taper

    def coverage(self, mip: int, scale: float = 1.0) -> np.ndarray:
        """``(L, h, w)`` ink coverage of every level at ``mip``; widths times ``scale``."""
        h, w = self.shapes[mip]
        st = self.strokes
        logt = np.zeros((self.levels, h, w))
        for lvl in range(1, self.levels):
            sel = (st["level"] == lvl) & (st["mip"] >= mip)
            logt[lvl] = _tam_raster(
                (h, w), {k: v[sel] for k, v in st.items()}, mip, self.width * scale, self.taper
            )
        return 1.0 - np.exp(np.cumsum(logt, axis=0))


def _tam_raster(shape, st: dict, mip: int, width: float, taper: float) -> np.ndarray:
    """Log transmission of strokes (mip-0 units) drawn periodically at ``mip``."""
    f = float(2**mip)
    out = np.zeros(shape)
    n = len(st["cx"])
    if width <= 0.0:
        return out
    for i in range(0, n, 256):
        j = slice(i, i + 256)
        out += segments_log_transmission(
            shape,
            st["cx"][j] / f,
            st["cy"][j] / f,
            st["theta"][j],
            st["length"][j] / f,
            np.full(len(st["cx"][j]), width),
            taper=taper,
            wrap=(True, True),
        )
    return out


def _place_tam(shape, levels: int, p: dict, rng: np.random.Generator) -> HatchingPlan:
    """Praun's order: tone levels light to dark, each filled from the coarsest mip to the finest.

    At every (level, mip) the strokes already there are those of the lighter
    level at this mip and those this level added at coarser mips; strokes
    are added until the level's ink coverage reaches its target, each the
    best of a few random candidates: the one over the most paper, with the
    paper blurred to about half the level's stroke spacing so strokes go
    into the widest gaps (evenly spread tone, not just any white texel).
    Levels whose tone is below ``cross_threshold`` add cross strokes until
    both directions are as many, then alternate.
    """
    width, taper = p["width"], p["taper"]
    shapes = _tam.mip_shapes(shape, keep=lambda m: p["length"] / 2**m >= 2.0 * width)
    targets = _tam.level_targets(levels, p["darkness"])
    tones = _tam.level_tones(levels)
    th0 = math.radians(p["angle"])
    thc = math.radians(p["cross_angle"])
    jit = math.radians(p["angle_jitter"])
    t_samples = np.linspace(-1.0, 1.0, _SCORE_SAMPLES)
    keys = ("cx", "cy", "theta", "length", "cross", "level", "mip")
    parts: dict[str, list[np.ndarray]] = {k: [] for k in keys}
    prev = [np.zeros(s) for s in shapes]  # log transmission of the lighter level, per mip

    def current(sel_fn) -> dict:
        cat = {k: np.concatenate(v) if v else np.zeros(0) for k, v in parts.items()}
        sel = sel_fn(cat) if len(cat["cx"]) else np.zeros(0, dtype=bool)
        return {k: v[sel] for k, v in cat.items()}

    for lvl in range(1, levels):
        crossing = tones[lvl] < p["cross_threshold"]
        for m in range(len(shapes) - 1, -1, -1):
            h, w = shapes[m]
            f = float(2**m)
            cum = prev[m].copy()
            inherited = current(lambda c, lvl=lvl, m=m: (c["level"] == lvl) & (c["mip"] > m))
            cum += _tam_raster((h, w), inherited, m, width, taper)
            present = current(lambda c, lvl=lvl, m=m: (c["level"] <= lvl) & (c["mip"] >= m))
            n_cross = int(present["cross"].astype(bool).sum())
            n_main = len(present["cx"]) - n_cross
            area = float(h * w)
            # Strokes no longer than the tile's shorter side (a tiny tile).
            longest = float(min(h, w))
            stroke_area = min(p["length"] / f, longest) * width * (1.0 - taper / 3.0)
            cov = 1.0 - float(np.exp(cum).mean())
            # Paper is judged at about half the spacing the level's strokes will have.
            sigma = max(_TAM_MIN_SIGMA, 0.5 * width / max(targets[lvl], 1e-3))
            while cov < targets[lvl]:
                need = area / stroke_area * math.log((1.0 - cov) / (1.0 - targets[lvl]))
                nb = int(np.clip(math.ceil(0.5 * need), 1, _MAX_BATCH))
                is_cross = np.zeros(nb, dtype=bool)
                if crossing:
                    lead = int(np.clip(n_main - n_cross, 0, nb))
                    is_cross[:lead] = True
                    is_cross[lead:] = (np.arange(nb - lead) % 2) == 0
                base = np.where(is_cross, th0 + thc, th0)
                shape_k = (nb, _TAM_CANDIDATES)
                cx = rng.random(shape_k) * w
                cy = rng.random(shape_k) * h
                th = base[:, None] + jit * rng.standard_normal(shape_k)
                jitter = 1.0 + _LENGTH_JITTER * (2.0 * rng.random(shape_k) - 1.0)
                ln = np.minimum(p["length"] / f * jitter, longest)
                s = 0.5 * ln[..., None] * t_samples
                sx = cx[..., None] + s * np.cos(th)[..., None]
                sy = cy[..., None] - s * np.sin(th)[..., None]
                paper = gaussian_filter(np.exp(cum), sigma, mode="wrap")
                score = sample_periodic(paper, sx, sy, (True, True)).mean(axis=-1)
                pick = np.argmax(score, axis=1)
                sel = np.arange(nb), pick
                batch = {
                    "cx": cx[sel] * f,
                    "cy": cy[sel] * f,
                    "theta": th[sel],
                    "length": ln[sel] * f,
                    "cross": is_cross.astype(np.float64),
                    "level": np.full(nb, float(lvl)),
                    "mip": np.full(nb, float(m)),
                }
                cum += _tam_raster((h, w), batch, m, width, taper)
                for k in keys:
                    parts[k].append(batch[k])
                n_cross += int(is_cross.sum())
                n_main += int(nb - is_cross.sum())
                cov = 1.0 - float(np.exp(cum).mean())
            prev[m] = cum
    st = {k: np.concatenate(v) if v else np.zeros(0) for k, v in parts.items()}
    st["cross"] = st["cross"].astype(bool)
    st["level"] = st["level"].astype(np.int64)
    st["mip"] = st["mip"].astype(np.int64)
    return HatchingPlan(shapes, levels, st, width, taper)


@register_tam(
    "hatching",
    params=TAM_PARAMS,
    summary="nested hatching levels, cross-hatched in the dark, drawn per mip level",
)
def _hatching_tam_plan(
    shape,
    *,
    levels,
    width,
    length,
    angle,
    angle_jitter,
    cross_angle,
    cross_threshold,
    darkness,
    taper,
    ink,
    paper,
    paper_alpha,
    detail_mode,
    detail_gamma,
    rng=None,
) -> HatchingPlan:
    """Place the strokes of a hatching TAM (the registry's builder; see :func:`hatching_tam`)."""
    p = {k: v for k, v in locals().items() if k in _TAM_LAYOUT}
    return _place_tam(_tam.check_tam_shape(shape), _tam.check_levels(levels), p, as_rng(rng))


@defaults_from((_tam.TAM_LEVELS, *TAM_PARAMS, _tam.TAM_DETAIL))
def hatching_tam(
    shape,
    *,
    levels,
    width,
    length,
    angle,
    angle_jitter,
    cross_angle,
    cross_threshold,
    darkness,
    taper,
    ink,
    paper,
    paper_alpha,
    detail_mode,
    detail_gamma,
    detail,
    rng=None,
) -> np.ndarray:
    """Hatching tonal art map (Praun et al. 2001): ``levels`` nested, tileable stroke images.

    Level 0 is bare paper; level ``k`` is hatched to ink coverage
    ``darkness * k / (levels - 1)``, keeping every stroke of level ``k - 1``
    at the same place (nested), and levels whose tone ``1 - k / (levels - 1)``
    is below ``cross_threshold`` add strokes at ``angle + cross_angle``
    (cross-hatching). Strokes wrap around both edges, so every level tiles.
    The strokes are placed together with the TAM's coarser mip levels
    (:func:`tonekit.generators.make_art_maps`), which is why this image is also mip 0
    of that chain.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of each level, at least 8 a side. Even sides that halve
        down to 16 give the art map its mip levels.
    levels : int
        Number of tone levels ``L`` (:data:`tonekit.generators.tam.TAM_LEVELS`), lightest first.
    width, length : float
        Stroke width and length in texels (length +-25 % per stroke, and at
        most the tile's shorter side).
    angle, angle_jitter, cross_angle : float
        Hatch direction (degrees, counter-clockwise on screen), its random
        spread, and the cross-hatch direction relative to it.
    cross_threshold : float
        Levels whose tone is below this are cross-hatched (0: never).
    darkness : float
        Ink coverage of the darkest level.
    taper : float
        Narrowing of stroke ends, 0 (none) to 1 (pointed).
    ink, paper : colour
        sRGB colours of strokes and paper (mixed in linear light).
    paper_alpha : float
        Alpha of bare paper; alpha is ``paper_alpha + (1 - paper_alpha) * ink``.
    detail_mode : {'none', 'thin', 'fade', 'flatten', 'transparent'}
        What falling detail does to the strokes, with strength
        ``s = detail ** detail_gamma``: ``thin`` draws them ``s`` times as
        wide, ``fade`` scales the ink by ``s``, ``flatten`` blends each level
        into its flat mean tone, ``transparent`` multiplies alpha by ``s``.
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
    >>> tam = hatching_tam((64, 64), levels=4, rng=0)
    >>> tam.shape, tam.dtype.name
    ((4, 64, 64, 4), 'float32')
    >>> lum = tam[..., 0].mean(axis=(1, 2))
    >>> bool((lum[1:] < lum[:-1]).all())  # darker level by level
    True
    """
    params = {k: v for k, v in locals().items() if k in _TAM_BY_NAME}
    return _public_tam.make_tam("hatching", shape, levels=levels, detail=detail, rng=rng, **params)
