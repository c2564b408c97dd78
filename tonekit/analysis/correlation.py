"""Masked rank correlation and response curves between image quantities and AOVs."""

from __future__ import annotations

import numpy as np

from ._validate import (
    AnalysisError,
    as_field,
    as_mask,
    check_choice,
    check_number,
    sample_indices,
)

#: Default number of masked pixels a correlation is computed on (random subset).
MAX_SAMPLES = 20_000


def _paired(a, b, mask, names):
    a = as_field(a, names[0])
    b = as_field(b, names[1], shape=a.shape)
    m = as_mask(mask, a.shape)
    return a[m], b[m]


def average_ranks(values) -> np.ndarray:
    """Ranks 1..n of a 1-D array, ties sharing their average rank.

    The same as ``scipy.stats.rankdata(values)`` (method "average"), about
    five times faster on float32 pixel values: one argsort and a vectorised
    pass over the runs of equal values.

    Examples
    --------
    >>> average_ranks([0.5, 0.1, 0.5, 0.9]).tolist()
    [2.5, 1.0, 2.5, 4.0]
    """
    v = np.asarray(values)
    if v.ndim != 1:
        raise AnalysisError(f"values: expected a 1-D array, got shape {v.shape}")
    n = v.size
    order = np.argsort(v)
    sv = v[order]
    new = np.empty(n, dtype=bool)
    new[:1] = True
    np.not_equal(sv[1:], sv[:-1], out=new[1:])
    ranks = np.empty(n, dtype=np.float64)
    starts = np.flatnonzero(new)
    if starts.size == n:  # no ties
        ranks[order] = np.arange(1, n + 1, dtype=np.float64)
        return ranks
    ends = np.append(starts[1:], n)
    # A run occupying sorted positions start..end-1 has ranks start+1..end.
    ranks[order] = np.repeat((starts + ends + 1) / 2.0, ends - starts)
    return ranks


def _centred_ranks(v: np.ndarray) -> np.ndarray | None:
    """Average ranks minus their mean, scaled to unit norm; None if constant."""
    r = average_ranks(v)
    r -= r.mean()
    norm = np.sqrt(np.einsum("i,i->", r, r))  # einsum: no BLAS thread start-up
    return r / norm if norm > 0 else None


def rank_correlations(
    fields, pairs, *, mask=None, max_samples: int | None = MAX_SAMPLES, rng=0
) -> dict[tuple[str, str], float]:
    """Spearman rho for several pairs of per-pixel quantities, ranking each quantity once.

    Gives exactly what :func:`spearman` gives for each pair with the same
    ``mask``, ``max_samples`` and ``rng`` (the same pixel subset is drawn).

    Parameters
    ----------
    fields : dict of str to array (H, W)
        The quantities, by name (all the same shape).
    pairs : iterable of (str, str)
        Names to correlate.
    mask, max_samples, rng
        As in :func:`spearman`.

    Returns
    -------
    dict
        ``{(a, b): rho}``; NaN where either quantity is constant.

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.tile(np.linspace(0, 1, 16, dtype=np.float32), (4, 1))
    >>> rank_correlations({"a": ramp, "b": -ramp}, [("a", "b")])
    {('a', 'b'): -1.0}
    """
    pairs = [tuple(p) for p in pairs]
    names = {n for p in pairs for n in p}
    for n in sorted(names):
        if n not in fields:
            raise AnalysisError(f"pairs: {n!r} is not one of the fields {sorted(fields)}")
    shape = None
    values = {}
    for n in sorted(names):
        f = as_field(fields[n], n, shape=shape)
        shape = f.shape
        values[n] = f
    m = as_mask(mask, shape)
    flat = np.flatnonzero(m)
    if flat.size < 3:
        raise AnalysisError(f"mask: expected at least 3 pixels to correlate, got {flat.size}")
    pick = sample_indices(flat.size, max_samples, rng)
    if pick is not None:
        flat = flat[pick]
    # Gather only the sampled pixels; 2-D indices also work on cropped views without a copy.
    rows, cols = np.divmod(flat, shape[1])
    ranks = {n: _centred_ranks(f[rows, cols]) for n, f in values.items()}
    return {(a, b): rank_rho(ranks[a], ranks[b]) for a, b in pairs}


def rank_rho(ra: np.ndarray | None, rb: np.ndarray | None) -> float:
    """Spearman rho from two :func:`_centred_ranks` results (NaN if either is None)."""
    if ra is None or rb is None:
        return float("nan")
    return float(np.clip(np.einsum("i,i->", ra, rb), -1, 1))


def spearman(a, b, *, mask=None, max_samples: int | None = MAX_SAMPLES, rng=0) -> float:
    """Spearman rank correlation of two per-pixel quantities over the masked pixels.

    Parameters
    ----------
    a, b : array (H, W)
        Any two scalar fields: luma, alpha, an AOV (depth, D, x, ...).
    mask : array of bool (H, W), optional
        Pixels to use; default all.
    max_samples : int or None
        Above this many masked pixels, a random subset of this size is used
        (the standard error of rho is about 1 / sqrt(n), so 20 000 pixels
        resolve rho to about 0.01). None uses every pixel.
    rng : None, int or numpy.random.Generator
        Randomness for the subset; the fixed default makes results repeatable.

    Returns
    -------
    float
        rho in [-1, 1] (ties get average ranks); NaN when either quantity is
        constant over the mask.

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.tile(np.linspace(0, 1, 16, dtype=np.float32), (4, 1))
    >>> spearman(ramp, ramp ** 3), spearman(ramp, 1 - ramp)
    (1.0, -1.0)
    """
    a = as_field(a, "a")
    b = as_field(b, "b", shape=a.shape)
    fields = {"a": a, "b": b}
    return rank_correlations(fields, [("a", "b")], mask=mask, max_samples=max_samples, rng=rng)[
        ("a", "b")
    ]


def response_curve(values, by, *, mask=None, bins=10, statistic: str = "mean", range=None):
    """A per-pixel quantity binned by another (an AOV): how a metric responds to depth, D, x...

    Parameters
    ----------
    values : array (H, W)
        The quantity to summarise (luma, alpha, a local-energy map...).
    by : array (H, W)
        The quantity to bin by (depth, angle, D, x AOV...).
    mask : array of bool (H, W), optional
        Pixels to use; default all.
    bins : int or 1-D array
        Number of equal-width bins over ``range``, or explicit bin edges.
    statistic : {"mean", "median", "std"}
        Summary of ``values`` in each bin.
    range : (low, high), optional
        Span of ``by`` to bin; default its min and max over the mask.

    Returns
    -------
    bin_centres : ndarray (B,)
    statistic : ndarray (B,)
        NaN in empty bins.
    counts : ndarray (B,) int
        Masked pixels in each bin.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.tile(np.linspace(0, 1, 10, dtype=np.float32), (2, 1))
    >>> centres, stat, counts = response_curve(2 * x, x, bins=2)
    >>> centres.tolist(), stat.round(3).tolist(), counts.tolist()
    ([0.25, 0.75], [0.444, 1.556], [10, 10])
    """
    v, b = _paired(values, by, mask, ("values", "by"))
    statistic = check_choice(statistic, "statistic", ("mean", "median", "std"))
    if np.ndim(bins) == 0:
        n = check_number(bins, "bins", low=1, integer=True)
        if range is None:
            lo, hi = float(b.min()), float(b.max())
        else:
            try:
                lo, hi = (float(r) for r in range)
            except (TypeError, ValueError) as exc:
                raise AnalysisError(f"range: expected (low, high), got {range!r}") from exc
        if not hi > lo:
            hi = lo + 1.0  # constant `by`: one populated bin rather than a crash
        edges = np.linspace(lo, hi, n + 1)
    else:
        edges = np.asarray(bins, dtype=np.float64)
        if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
            raise AnalysisError(f"bins: expected increasing bin edges, got {bins!r}")
    nb = edges.size - 1
    idx = np.searchsorted(edges, b, side="right") - 1
    idx[b == edges[-1]] = nb - 1  # the last bin is closed on the right
    keep = (idx >= 0) & (idx < nb)
    idx, v = idx[keep], v[keep].astype(np.float64)
    counts = np.bincount(idx, minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        if statistic == "mean":
            stat = np.bincount(idx, weights=v, minlength=nb) / counts
        elif statistic == "std":
            mean = np.bincount(idx, weights=v, minlength=nb) / counts
            sq = np.bincount(idx, weights=v * v, minlength=nb) / counts
            stat = np.sqrt(np.clip(sq - mean * mean, 0.0, None))
        else:
            order = np.lexsort((v, idx))
            stat = np.full(nb, np.nan)
            starts = np.concatenate([[0], np.cumsum(counts)])
            sv = v[order]
            for k in np.nonzero(counts)[0]:
                stat[k] = np.median(sv[starts[k] : starts[k + 1]])
    stat = np.where(counts > 0, stat, np.nan)
    return 0.5 * (edges[:-1] + edges[1:]), stat, counts
