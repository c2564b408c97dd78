"""Quality checks for a tone-detail texture (x along columns, D down rows; row 0 = full detail).

:func:`texture_report` measures (a flat dict of numbers, what ``tonekit analyze --texture
--json`` prints); :data:`TEXTURE_METRICS` gives each number's unit and meaning;
:func:`texture_verdicts` turns the numbers into yes/no answers for the properties a
tone texture claims (tone rises along x, alpha within [0, 1], the pattern tiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ._validate import AnalysisError, as_image, check_number
from .correlation import spearman
from .tone import luma

#: The tone is compared between this many equal slices of the width for the
#: monotonic-tone verdict: jitter of stipple or hatching inside a slice is not a reversal.
TONE_SLICES = 16

#: The tone "rises" when it never falls by more than this between those slices: 2 % of
#: the grey range, about 5 of 255 levels, below a visible step (the dots of a small
#: stipple texture do fall more: a 64 x 32 stipple has too few dots per slice).
TONE_TOL = 0.02

#: A pattern tiles along an axis when the step across the wrap is at most this many
#: times the steps between neighbouring columns (rows) next to it.
SEAM_LIMIT = 2.0

_SEAM = "step across the wrap / steps next to it along {a}: 1 = seamless, 0 = edges identical"

#: ``name -> (unit, meaning)`` of every :func:`texture_report` value, for tables
#: (``tonekit analyze --texture``). Units: ``luma`` is Rec. 709 luma of the sRGB values in
#: [0, 1]; ``rho`` a Spearman rank correlation in [-1, 1]; ``ratio`` a quotient of steps
#: (``inf``: a jump across the wrap between edges that are otherwise flat).
TEXTURE_METRICS: dict[str, tuple[str, str]] = {
    "tone_monotonic_fraction": ("fraction", "column steps of the mean luma not falling > tol"),
    "tone_max_reversal": ("luma", f"largest fall between 1/{TONE_SLICES} slices of the width"),
    "tone_spearman": ("rho", "column-mean luma vs x (1 = strictly rising)"),
    "tone_start": ("luma", "mean of the first 1/16 of the columns (unlit end)"),
    "tone_end": ("luma", "mean of the last 1/16 of the columns (lit end)"),
    "detail_top": ("luma RMS", "high-pass of the first 1/8 of the rows (full detail)"),
    "detail_bottom": ("luma RMS", "high-pass of the last 1/8 of the rows (coarse)"),
    "detail_spearman": ("rho", "row detail vs D (> 0: detail falls toward the coarse rows)"),
    "seam_x": ("ratio", _SEAM.format(a="x")),
    "seam_y": ("ratio", _SEAM.format(a="y")),
    "seam_x_detrended": ("ratio", "seam_x less the column means (the tone ramp)"),
    "seam_y_detrended": ("ratio", "seam_y less the row means (the detail falloff)"),
    "alpha_min": ("alpha", "smallest"),
    "alpha_max": ("alpha", "largest"),
    "alpha_mean": ("alpha", "mean"),
    "alpha_spearman_d": ("rho", "row-mean alpha vs D (n/a: alpha is constant)"),
}


def _seam_ratio(img: np.ndarray, axis: int, k: int = 1) -> float:
    """Step across the wrap seam along ``axis`` over the steps next to it.

    Mean |first - last| slice divided by the mean of the ``k`` neighbour
    differences on each side of the seam: about 1 where the texture
    continues smoothly across the wrap, large where it jumps.
    """
    n = img.shape[axis]
    k = max(1, min(k, (n - 1) // 2))
    first = np.take(img, 0, axis=axis)
    last = np.take(img, -1, axis=axis)
    seam = float(np.abs(first - last).mean())
    steps = np.abs(np.diff(img, axis=axis))
    near = np.concatenate(
        [np.take(steps, range(k), axis=axis), np.take(steps, range(n - 1 - k, n - 1), axis=axis)],
        axis=axis,
    )
    interior = float(near.mean())
    if interior == 0.0:
        return 1.0 if seam == 0.0 else float("inf")
    return seam / interior


def _alpha_of(tex: np.ndarray) -> np.ndarray:
    c = tex.shape[2]
    return tex[..., c - 1] if c in (2, 4) else np.ones(tex.shape[:2], np.float32)


def _spearman_1d(values: np.ndarray, coord: np.ndarray) -> float:
    return spearman(values[None, :], coord[None, :], max_samples=None)


def texture_profiles(texture, *, sigma: float = 2.0) -> dict[str, np.ndarray]:
    """The 1-D profiles :func:`texture_report` summarises (and ``tonekit analyze --plot`` draws).

    Returns
    -------
    dict
        ``x`` (W,) tone coordinate 0..1 and ``tone`` (W,) the column-mean
        luma; ``D`` (H,) detail coordinate 1..0 (row 0 = full detail)
        with ``detail`` (H,) each row's RMS of ``luma - blur(sigma)``
        (reflected borders; the ``3 sigma`` columns at each side are left
        out so the tone ramp's ends do not read as detail) and ``alpha``
        (H,) each row's mean alpha.

    Examples
    --------
    >>> import numpy as np
    >>> p = texture_profiles(np.zeros((8, 16, 4), np.float32))
    >>> p["tone"].shape, p["detail"].shape
    ((16,), (8,))
    """
    tex = as_image(texture, "texture", allow_2d=False)
    h, w, c = tex.shape
    if h < 3 or w < 3:
        raise AnalysisError(f"texture: expected at least 3x3 pixels, got shape {tex.shape}")
    sigma = check_number(sigma, "sigma", low=0, low_open=True)
    lum = luma(tex)
    # Detail: what a blur removes. The tone ramp along x would add a residual
    # at the left and right borders (a reflected ramp has a kink), so those
    # columns are left out when the texture is wide enough.
    blurred = cv2.GaussianBlur(lum, (0, 0), sigma, borderType=cv2.BORDER_REFLECT)
    reach = int(np.ceil(3 * sigma))
    cols = slice(reach, w - reach) if w > 4 * reach else slice(None)
    resid = (lum - blurred)[:, cols]
    alpha = _alpha_of(tex)
    return {
        "x": np.linspace(0.0, 1.0, w),
        "tone": lum.mean(axis=0, dtype=np.float64),
        "D": np.linspace(1.0, 0.0, h),
        "detail": np.sqrt(np.mean(resid * resid, axis=1, dtype=np.float64)),
        "alpha": alpha.mean(axis=1, dtype=np.float64),
    }


def texture_report(texture, *, tol: float = 0.01, sigma: float = 2.0) -> dict[str, float]:
    """Check a tone texture: tone rises along x, detail falls along y, seams, alpha range.

    Parameters
    ----------
    texture : array (H, W, C)
        A tone texture (C = 4: sRGB + straight alpha; 1..3 accepted), row 0 =
        full detail (D = 1), column 0 = unlit (x = 0).
    tol : float
        A step of the column-mean luma counts as monotonic when it does
        not fall by more than this (1 % of the grey range: the jitter of
        hatching or stipple within one tone level is not a reversal).
    sigma : float
        Scale (px) of the Gaussian whose residual is the "detail" of a row.

    Returns
    -------
    dict
        Tone along x, from the column means of luma:
        ``tone_monotonic_fraction`` (steps that do not fall),
        ``tone_spearman`` (rho of column mean vs x; 1 = strictly rising),
        ``tone_max_reversal`` (largest fall of the mean luma between consecutive
        1/16 slices of the width: 0 when the tone never falls),
        ``tone_start`` / ``tone_end`` (mean of the first / last 1/16 of columns).
        Detail along y, from each row's RMS of ``luma - blur(sigma)``:
        ``detail_top`` / ``detail_bottom`` (mean over the first / last 1/8 of
        rows) and ``detail_spearman`` (rho of row detail vs D; positive when
        detail falls towards the coarse bottom rows).
        Tileability: ``seam_x`` (mean |column 0 - last column| over the mean
        difference between neighbouring columns next to the seam, one on each
        side, all channels; about 1 when the texture wraps seamlessly, large
        when it does not), ``seam_y``
        likewise for rows, and ``seam_x_detrended`` / ``seam_y_detrended``
        with the column (row) mean profile removed first, so the tone ramp
        itself does not count as a seam.
        Alpha: ``alpha_min``, ``alpha_max``, ``alpha_mean`` and
        ``alpha_spearman_d`` (rho of row-mean alpha vs D; NaN if constant).

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (32, 1, 4))
    >>> r = texture_report(ramp)
    >>> r["tone_monotonic_fraction"], round(r["tone_spearman"], 6)
    (1.0, 1.0)
    """
    tol = check_number(tol, "tol", low=0)
    prof = texture_profiles(texture, sigma=sigma)
    tex = as_image(texture, "texture", allow_2d=False)
    h, w, _ = tex.shape

    col = prof["tone"]
    edge_c = max(1, w // 16)
    out = {
        "tone_monotonic_fraction": float(np.mean(np.diff(col) >= -tol)),
        "tone_max_reversal": _max_reversal(col),
        "tone_spearman": _spearman_1d(col, prof["x"]),
        "tone_start": float(col[:edge_c].mean()),
        "tone_end": float(col[-edge_c:].mean()),
    }
    row_detail = prof["detail"]
    edge_r = max(1, h // 8)
    out["detail_top"] = float(row_detail[:edge_r].mean())
    out["detail_bottom"] = float(row_detail[-edge_r:].mean())
    out["detail_spearman"] = _spearman_1d(row_detail, prof["D"])

    out["seam_x"] = _seam_ratio(tex, axis=1)
    out["seam_y"] = _seam_ratio(tex, axis=0)
    out["seam_x_detrended"] = _seam_ratio(tex - tex.mean(axis=0, keepdims=True), axis=1)
    out["seam_y_detrended"] = _seam_ratio(tex - tex.mean(axis=1, keepdims=True), axis=0)

    alpha = _alpha_of(tex)
    out["alpha_min"] = float(alpha.min())
    out["alpha_max"] = float(alpha.max())
    out["alpha_mean"] = float(alpha.mean())
    out["alpha_spearman_d"] = _spearman_1d(prof["alpha"], prof["D"])
    return out


def _max_reversal(col: np.ndarray) -> float:
    """Largest fall of the mean between consecutive slices of ``col`` (0 if it never falls)."""
    slices = np.array([c.mean() for c in np.array_split(col, min(TONE_SLICES, len(col)))])
    return float(max(0.0, -np.diff(slices).min())) if len(slices) > 1 else 0.0


@dataclass(frozen=True)
class Verdict:
    """The answer for one property a tone texture claims.

    ``claim`` says the property ("tone rises along x"), ``ok`` whether it holds,
    ``evidence`` the numbers behind the answer, and ``required`` whether a strict
    check (``tonekit analyze --texture --strict``) fails when it does not hold.
    """

    claim: str
    ok: bool
    evidence: str
    required: bool


def _ratio_text(r: float) -> str:
    if math.isinf(r):
        return "a jump across the wrap between otherwise flat edges"
    if r == 0.0:
        return "opposite edges identical"
    return f"wrap step {r:.2f}x the steps next to it"


def texture_verdicts(
    report: dict[str, float],
    *,
    tileable: str = "",
    tol: float = TONE_TOL,
    seam_limit: float = SEAM_LIMIT,
    value_range: tuple[float, float] | None = None,
) -> list[Verdict]:
    """Yes/no answers, with their evidence, for what a tone texture claims.

    Always required:

    - **tone rises along x**: the mean luma never falls by more than ``tol`` between
      consecutive 1/16 slices of the width, and the lit end is lighter than the unlit end;
    - **values within [0, 1]**: the texture is sRGB colour and alpha in [0, 1].
      ``value_range`` is the ``(min, max)`` of the values as stored (a float EXR can
      hold anything; :mod:`tonekit.io` clips on load, so pass the file's own range);
      without it, the report's alpha range is checked.

    **The pattern tiles along x / y** (the detrended seam ratio is at most
    ``seam_limit``) is answered for both axes and required only for the axes in
    ``tileable`` (``"x"``, ``"y"``, ``"xy"``): most tone textures do not tile, since x
    is a ramp and D changes down the rows. The seam ratio is a heuristic: fine random
    patterns (stipple, thin hatching) step nearly as much between neighbouring columns
    as across a wrap that does not match, so they can pass without tiling.

    ``report`` is a :func:`texture_report` result.

    Examples
    --------
    >>> ramp = np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (32, 1, 4))
    >>> [(v.claim, v.ok) for v in texture_verdicts(texture_report(ramp))][:2]
    [('tone rises along x', True), ('values within [0, 1]', True)]
    """
    tol = check_number(tol, "tol", low=0)
    seam_limit = check_number(seam_limit, "seam_limit", low=0, low_open=True)
    if not isinstance(tileable, str) or not set(tileable) <= {"x", "y"}:
        raise AnalysisError(f"tileable: expected 'x', 'y', 'xy' or '', got {tileable!r}")
    rev, start, end = report["tone_max_reversal"], report["tone_start"], report["tone_end"]
    rising = rev <= tol and end > start
    tone = (
        f"max reversal {100 * rev:.1f} % between 1/{TONE_SLICES} slices of the width, "
        f"limit {100 * tol:g} %; luma {start:.2f} -> {end:.2f}"
    )
    alpha = f"alpha {report['alpha_min']:.2f} .. {report['alpha_max']:.2f}"
    alpha += f", mean {report['alpha_mean']:.2f}"
    if value_range is None:
        lo, hi = report["alpha_min"], report["alpha_max"]
        values = alpha
    else:
        lo, hi = (float(v) for v in value_range)
        values = f"stored {lo:.3g} .. {hi:.3g}; {alpha}"
        if not (0.0 <= lo and hi <= 1.0):
            values += "; tonekit clips to [0, 1] when it loads the file"
    out = [
        Verdict("tone rises along x", rising, tone, True),
        Verdict("values within [0, 1]", 0.0 <= lo and hi <= 1.0, values, True),
    ]
    for axis in ("x", "y"):
        r = report[f"seam_{axis}_detrended"]
        why = f"{_ratio_text(r)}, limit {seam_limit:g}x"
        out.append(Verdict(f"pattern tiles along {axis}", r <= seam_limit, why, axis in tileable))
    return out
