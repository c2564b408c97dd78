"""Turning a noise field into tone (private helpers of :func:`tonekit.generators.noise.noise`).

The texture thresholds rank-equalised noise against the tone x, then
adjusts one threshold per column (and frame) so that the column's mean
luminance rises monotonically along x whatever the kind, the seed or where
the noise happens to be dark, and is pulled towards (``tone_match = 1``:
onto) the mean luminance of the plain dark-to-light ramp. See :func:`fit_tone`.
"""

from __future__ import annotations

import numpy as np

from .color import luminance

#: Bisection steps for the per-column threshold: the interval starts about
#: 2 wide, so 26 halvings leave < 3e-8, far below one 16-bit level.
_BISECTION_STEPS = 26
_LUT_SIZE = 1025


def equalise(field: np.ndarray) -> np.ndarray:
    """Rank-transform ``field`` (any shape) to a uniform distribution on (0, 1).

    A pointwise monotone map over the whole array (all frames together), so
    tiling and looping survive and every kind, octave count and ridging
    becomes alike for the threshold's ``softness``.
    """
    flat = field.ravel()
    order = np.argsort(flat, kind="stable")
    u = np.empty(flat.size, dtype=np.float32)
    u[order] = ((np.arange(flat.size, dtype=np.float64) + 0.5) / flat.size).astype(np.float32)
    return u.reshape(field.shape)


def luminance_lut(dark, light) -> np.ndarray | None:
    """Luminance of ``dark + v * (light - dark)`` sampled at v = 0..1, or None.

    None when it is not strictly increasing in v (e.g. light darker than
    dark, or colour pairs whose channels cross); the fit then works on the
    grey value v instead of luminance.
    """
    v = np.linspace(0.0, 1.0, _LUT_SIZE, dtype=np.float32)[:, None]
    dark = np.asarray(dark, dtype=np.float32)
    light = np.asarray(light, dtype=np.float32)
    lut = luminance(dark + v * (light - dark)).astype(np.float64)
    return lut if np.all(np.diff(lut) > 0) else None


def _lookup(lut):
    """Piecewise-linear evaluation of a LUT sampled uniformly on [0, 1] (or identity).

    A direct index into the uniform grid; ``np.interp``'s binary search was
    the texture's bottleneck.
    """
    if lut is None:
        return lambda v: v
    lut32 = lut.astype(np.float32)
    step = np.append(np.diff(lut32), np.float32(0))
    top = np.float32(_LUT_SIZE - 1)

    def lum(v):
        pos = np.clip(v, 0.0, 1.0) * top
        i = pos.astype(np.intp)  # floor, as pos >= 0
        return lut32[i] + (pos - i) * step[i]

    return lum


def _soft_step(u, thr, softness):
    if softness == 0:
        return (u > thr).astype(np.float32)
    return np.clip((u - thr) * np.float32(1.0 / softness) + np.float32(0.5), 0.0, 1.0)


def _bisect(column_mean, target, shape):
    """Per-column threshold theta with ``column_mean(theta) <= target``, as close as possible.

    ``column_mean`` must be non-increasing in theta, equal to the all-light
    mean at ``theta = lo`` and to the all-dark mean at ``theta = hi``.
    """
    lo = np.full(shape, _LO, dtype=np.float32)
    hi = np.full(shape, _HI, dtype=np.float32)
    for _ in range(_BISECTION_STEPS):
        mid = np.float32(0.5) * (lo + hi)
        too_light = column_mean(mid) > target
        lo = np.where(too_light, mid, lo)
        hi = np.where(too_light, hi, mid)
    # hi keeps mean <= target and is exact at both ends (all dark at x = 0;
    # at x = 1 it has converged onto the all-light bound).
    return hi


_LO, _HI = -0.51, 1.51  # beyond u +- softness / 2 for every softness in [0, 1]


def fit_tone(u, x, amount, softness, lut, tone_match):
    """Grey value ``v`` per pixel: noise thresholded against x, column means kept monotonic.

    ``v = (1 - a) * x + a * step(u - theta)`` with ``a = amount`` (scalar or
    per row) and ``step`` a linear ramp of width ``softness`` (hard when 0).

    1. ``theta0(x)`` is the threshold that would give the plain ramp's mean
       luminance ``lum(x)`` if every column held perfectly uniform noise; with
       it the pattern is the field's own level sets (the natural look), but a
       column where the noise happens to be dark is darker than its neighbours.
    2. Those natural column means ``m`` are made monotonic with the least
       change that needs no search: the average of their running maximum
       from the left and running minimum from the right (unchanged where
       ``m`` already rises).
    3. The target is ``(1 - tone_match) * monotone(m) + tone_match * lum(x)``
       and theta is refitted per column and frame by bisection to meet it.

    With ``softness > 0`` the column mean is continuous in theta and the fit
    exact to ~1e-7, so the mean luminance is non-decreasing along x, strictly
    increasing for ``tone_match > 0`` and equal to the ramp's for 1. A hard
    step moves in whole pixels: the mean is then up to one pixel's weight below
    the target. ``lum`` comes from ``lut`` (the grey value itself when None).

    Parameters
    ----------
    u : (F, H, W) float32, uniform noise in (0, 1).
    x : (W,) tone of each column.
    amount : float or (H, 1) array in [0, 1].
    """
    lum = _lookup(lut)

    x = x.astype(np.float32)
    n_frames, height, width = u.shape
    amount = np.asarray(amount, dtype=np.float32)
    if amount.ndim == 0:
        amount = np.broadcast_to(amount, (height, 1))
    target = lum(x)

    def tone(noise, theta, a, base=None):
        # base: (1 - a) * x, the same every bisection step, made once by the caller.
        if base is None:
            base = (np.float32(1) - a) * x
        return base + a * _soft_step(noise, theta, softness)

    # 1. ideal uniform noise: quantiles q against a sample of the row amounts
    q = ((np.arange(_IDEAL_QUANTILES, dtype=np.float32) + 0.5) / _IDEAL_QUANTILES)[None, :, None]
    a_ideal = np.unique(amount)
    if a_ideal.size > _IDEAL_ROWS:  # the fade ramp: a sample of its amounts is enough
        a_ideal = np.quantile(a_ideal, np.linspace(0, 1, _IDEAL_ROWS)).astype(np.float32)
    a_ideal = a_ideal[:, None, None]  # (S, 1, 1)
    # Column by column in blocks (each column's bisection is its own): the (S, Q, W)
    # intermediates of a block stay in the CPU cache. Same operations, same values.
    theta0 = np.empty(width, dtype=np.float32)
    for c0 in range(0, width, _IDEAL_BLOCK):
        cols = slice(c0, min(width, c0 + _IDEAL_BLOCK))
        base = (np.float32(1) - a_ideal) * x[cols]
        theta0[cols] = _bisect(
            lambda th, base=base: lum(base + a_ideal * _soft_step(q, th, softness)).mean(
                axis=(0, 1)
            ),
            target[cols],
            (cols.stop - cols.start,),
        )
    # 2. natural column means with the real noise, made monotonic
    base = (np.float32(1) - amount) * x
    natural = lum(tone(u, theta0, amount, base)).mean(axis=1, keepdims=True)  # (F, 1, W)
    rising = np.maximum.accumulate(natural, axis=2)
    falling = np.minimum.accumulate(natural[..., ::-1], axis=2)[..., ::-1]
    monotone = np.float32(0.5) * (rising + falling)
    goal = (np.float32(1) - np.float32(tone_match)) * monotone + np.float32(tone_match) * target
    # The ends are exact by contract (pure dark at x = 0, pure light at x = 1);
    # they are the extreme means, so pinning them keeps the goal monotonic.
    goal[..., 0] = target[0]
    goal[..., -1] = target[-1]
    # 3. refit per column and frame
    theta = _bisect(
        lambda th: lum(tone(u, th, amount, base)).mean(axis=1, keepdims=True),
        goal,
        (n_frames, 1, width),
    )
    return tone(u, theta, amount, base)


_IDEAL_QUANTILES = 48
_IDEAL_ROWS = 16
#: Columns per block of the ideal-noise bisection.
_IDEAL_BLOCK = 64
