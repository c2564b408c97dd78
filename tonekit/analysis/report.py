"""Whole-frame reports: every metric of a render (colour + AOVs) by name."""

from __future__ import annotations

import contextvars
import os
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from ._filters import box_index, erode, masked_box, masked_count_at, masked_mean_at
from ._validate import (
    AnalysisError,
    as_image,
    as_mask,
    inputs_checked,
    sample_indices,
    scan_finite,
)
from .alpha import alpha_channel
from .correlation import MAX_SAMPLES, _centred_ranks, rank_rho, response_curve
from .dots import dot_stats
from .edges import _laplacian_var, _mean_square, dog_map, edge_map, laplacian_support
from .orientation import _gradient_products, _summary, integrate
from .similarity import mean_chroma
from .tone import _local_contrast_at, luma, tone_levels

#: The renderer's vector AOVs and their channel counts (tonekit.renderer.Frame); the
#: others (alpha, x, D, depth, coverage) are scalar.
VECTOR_AOVS = {"normal": 3, "uv": 2}

#: AOVs that image quantities are correlated with (``angle`` is derived from ``normal``).
DRIVERS = ("depth", "angle", "D", "x")

#: Window (px) of the local maps correlated with the drivers.
LOCAL_WINDOW = 9


def aovs_from_channels(channels: dict) -> dict[str, np.ndarray]:
    """Renderer AOVs from an EXR's named channels (``tonekit.io.read_channels``).

    ``normal.X/Y/Z`` become ``normal`` (H, W, 3) and ``uv.U/V`` ``uv``
    (H, W, 2); other channels are passed on as they are.

    Examples
    --------
    >>> import numpy as np
    >>> ch = {"depth": np.ones((2, 2)), "uv.U": np.zeros((2, 2)), "uv.V": np.ones((2, 2))}
    >>> sorted(aovs_from_channels(ch)), aovs_from_channels(ch)["uv"].shape
    (['depth', 'uv'], (2, 2, 2))
    """
    out: dict[str, np.ndarray] = {}
    groups = {"normal": ("X", "Y", "Z"), "uv": ("U", "V")}
    used = set()
    for name, comps in groups.items():
        keys = [f"{name}.{c}" for c in comps]
        present = [k in channels for k in keys]
        if all(present):
            out[name] = np.stack([np.asarray(channels[k], np.float32) for k in keys], axis=-1)
            used.update(keys)
        elif any(present):
            missing = [k for k, p in zip(keys, present, strict=True) if not p]
            raise AnalysisError(f"aovs: channel group {name!r} is missing {missing}")
    for k, v in channels.items():
        if k not in used:
            out[k] = np.asarray(v, np.float32)
    return out


def _check_aovs(aovs, shape, *, deferred: list | None = None) -> dict[str, np.ndarray]:
    """Validated AOVs; with ``deferred`` (a list), their NaN scan is left to the caller.

    The scan of the ``coverage`` AOV is never deferred: the mask is made from it.
    Each deferred item is ``(name, array)`` for :func:`scan_finite`.
    """
    if aovs is None:
        return {}
    if not isinstance(aovs, dict):
        raise AnalysisError(f"aovs: expected a dict of name -> array, got {type(aovs).__name__}")
    out = {}
    for k, v in aovs.items():
        name = f"aovs[{k!r}]"
        if deferred is not None and k != "coverage":
            with inputs_checked():
                arr = as_image(v, name)
            deferred.append((name, arr))
        else:
            arr = as_image(v, name)
        want = VECTOR_AOVS.get(k)
        if want is not None and (arr.ndim != 3 or arr.shape[2] != want):
            raise AnalysisError(f"{name}: expected (H, W, {want}), got shape {arr.shape}")
        if want is None and arr.ndim == 3:
            if arr.shape[2] != 1:
                continue  # an unknown multi-channel AOV: nothing here measures it
            arr = arr[..., 0]
        if arr.shape[:2] != tuple(shape):
            raise AnalysisError(
                f"{name}: expected the colour's size {tuple(shape)}, got {arr.shape[:2]}"
            )
        out[k] = arr
    return out


def _scan_all(deferred) -> None:
    for name, arr in deferred:
        scan_finite(arr, name)


def view_angle(normal) -> np.ndarray:
    """The X^2-Toon angle (Eq. 1) in degrees from a view-space normal AOV.

    a = acos(-f.n) with f the camera's look-at vector, (0, 0, -1) in view
    space, so a = acos(n_z): 0 facing the camera, 90 at the silhouette.

    Examples
    --------
    >>> import numpy as np
    >>> view_angle(np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]])).tolist()
    [[0.0, 90.0]]
    """
    n = as_image(normal, "normal", allow_2d=False)
    if n.shape[2] != 3:
        raise AnalysisError(f"normal: expected (H, W, 3), got shape {n.shape}")
    return np.degrees(np.arccos(np.clip(n[..., 2], -1.0, 1.0)))


def local_maps(color, aovs=None, *, mask=None) -> dict[str, np.ndarray]:
    """The per-pixel quantities that reports correlate with the AOVs, by name.

    ``luma`` (see :func:`luma`); ``alpha`` (the ``alpha`` AOV if given,
    else the colour's alpha channel, else absent); ``hf``: local
    high-frequency energy, the squared difference-of-Gaussians response
    (sigma 1, ratio 1.6) averaged over a 9 px box; ``ink``: the fraction of
    dark pixels (luma < 0.5) in a 9 px box, a local dot/stroke density.
    ``hf`` and ``ink`` average over the masked pixels only (default mask:
    the coverage AOV, if given), so the background does not leak in at
    silhouettes.

    Examples
    --------
    >>> import numpy as np
    >>> sorted(local_maps(np.zeros((16, 16, 4), np.float32)))
    ['alpha', 'hf', 'ink', 'luma']
    """
    img = as_image(color, "color")
    ao = _check_aovs(aovs, img.shape[:2])
    m = _frame_mask(mask, ao, img.shape[:2])
    lum = luma(img)
    return _local_maps(img, lum, ao, m)


def _alpha_of(img, ao):
    """The alpha a report measures: the alpha AOV, else the colour's alpha, else None."""
    if "alpha" in ao:
        return ao["alpha"]
    if img.ndim == 3 and img.shape[2] in (2, 4):
        return alpha_channel(img, "color")
    return None


def _local_maps(img, lum, ao, m):
    mm = None if m.all() else m
    maps = {"luma": lum}
    alpha = _alpha_of(img, ao)
    if alpha is not None:
        maps["alpha"] = alpha
    dog = dog_map(lum, mask=mm)
    maps["hf"] = masked_box(dog * dog, mm, LOCAL_WINDOW)
    maps["ink"] = masked_box((lum < 0.5).astype(np.float32), mm, LOCAL_WINDOW)
    return maps


def _frame_mask(mask, ao, shape):
    if mask is not None:
        return as_mask(mask, shape)
    if "coverage" in ao:
        cov = ao["coverage"] > 0.5
        if not cov.any():
            raise AnalysisError("aovs['coverage']: no pixel is covered, nothing to measure")
        return cov
    return np.ones(shape, dtype=bool)


#: Margin (px) kept around the mask's bounding box: more than the reach of any
#: filter in the report (structure tensor: pre-blur 4 + Scharr 1 + window 12).
CROP_MARGIN = 32


def _crop_box(m: np.ndarray, margin: int = CROP_MARGIN) -> tuple[slice, slice]:
    """Slices of the mask's bounding box grown by ``margin``, clipped to the frame."""
    rows = np.flatnonzero(m.any(axis=1))
    cols = np.flatnonzero(m.any(axis=0))
    h, w = m.shape
    return (
        slice(max(0, rows[0] - margin), min(h, rows[-1] + margin + 1)),
        slice(max(0, cols[0] - margin), min(w, cols[-1] + margin + 1)),
    )


def _interior(m: np.ndarray) -> np.ndarray:
    """The mask without a 2 px rim, where Canny sees the silhouette (if anything is left)."""
    inner = erode(m, 2)
    return inner if inner.any() else m


class _Lane:
    """A second thread for metrics that do not depend on each other (or none: run inline).

    The numbers never depend on it: each task computes its own values with the
    same operations; only the wall time changes. cv2 and NumPy release the GIL
    in their loops, so two lanes use two cores. The worker takes tasks from the
    front of its queue; :meth:`steal` lets the main thread run, from the back,
    those not started yet, so that neither lane idles while the other has
    work. A fresh thread per report keeps it safe across ``fork`` and
    concurrent reports.
    """

    def __init__(self, parallel: bool):
        use = parallel and (os.cpu_count() or 1) > 1
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="tonekit-report") if use else None
        self._tasks: list[_Task] = []

    def submit(self, fn, *args) -> _Task:
        task = _Task(self._pool, fn, args)
        self._tasks.append(task)
        return task

    def steal(self) -> None:
        """Run here every queued task the worker has not started (the newest first)."""
        for task in reversed(self._tasks):
            if not task.run_here():
                break  # the worker started this one, so every older one too

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


class _Task:
    """One queued call; inline (run when its result is wanted) without a worker."""

    def __init__(self, pool, fn, args):
        self._call = (fn, args)
        self._done = False
        self._value = None
        # The worker runs in a copy of this context: ``inputs_checked`` holds there too.
        self._future = (
            None if pool is None else pool.submit(contextvars.copy_context().run, fn, *args)
        )

    def run_here(self) -> bool:
        """Run now in this thread unless the worker has started it; False if it has."""
        if self._future is not None and not self._future.cancel():
            return False
        if not self._done:
            self._future = None
            fn, args = self._call
            self._value, self._done = fn(*args), True
        return True

    def result(self):
        if self._future is not None:
            return self._future.result()
        self.run_here()
        return self._value


def frame_report(
    color, aovs=None, *, mask=None, max_samples: int = MAX_SAMPLES, rng=0, parallel: bool = True
) -> dict[str, float]:
    """Every frame metric by name: tone, detail, strokes, dots, alpha, colour and AOV correlations.

    Parameters
    ----------
    color : array (H, W, C)
        The frame's colour (sRGB, straight alpha if C = 4) or any image.
    aovs : dict, optional
        Renderer AOVs (``Frame.aovs`` or :func:`aovs_from_channels` of an
        EXR): ``alpha``, ``x``, ``D``, ``depth``, ``coverage`` (H, W),
        ``normal`` (H, W, 3, view space), ``uv`` (H, W, 2). Any subset.
    mask : array of bool (H, W), optional
        Pixels to measure; default the ``coverage`` AOV, else every pixel.
    max_samples : int
        Pixel-wise statistics that do not depend on where a pixel is
        (percentiles, tone levels, chroma, local contrast, rank
        correlations) use a random subset of this many masked pixels; the
        rest use every pixel. Same subset for all of them, drawn from ``rng``.
    rng : None, int or numpy.random.Generator
        Fixed by default so that reports are repeatable.
    parallel : bool
        Compute independent metrics in a second thread (on a machine with
        more than one core). The values are the same either way; pass False
        when running many reports in parallel processes already.

    Returns
    -------
    dict of str to float
        ``pixels`` (masked count), ``covered_fraction`` (mask share of the
        frame); luma (see :func:`luma`) ``luma_mean``, ``luma_std``,
        ``luma_p5``, ``luma_p50``, ``luma_p95``; ``tone_levels``;
        ``local_contrast`` (15 px);
        ``edge_density`` (Canny, on the mask less a 2 px rim, so the
        silhouette is not an edge); ``laplacian_var``, ``dog_energy``,
        ``orientation``, ``coherence``, ``local_coherence`` (each ignores
        the background, see their functions); ``dot_count``, ``dot_density``,
        ``dot_mean_area``, ``dot_min_distance``, ``dot_lf_ratio`` (see
        :func:`dot_stats`); ``alpha_mean``, ``alpha_coverage`` (if there is
        an alpha); ``mean_chroma`` (if colour); and Spearman
        ``rho_<q>_<aov>`` for q in luma, alpha, hf, ink (see
        :func:`local_maps`) and each AOV in depth, angle (the X^2-Toon
        angle acos(n_z) of the view-space normal), D, x that is present.
        NaN marks a value that is undefined (a constant AOV, too few dots).

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.tile(np.linspace(0, 1, 64, dtype=np.float32)[None, :, None], (64, 1, 3))
    >>> r = frame_report(ramp, {"x": ramp[..., 0]})
    >>> round(r["rho_luma_x"], 6)
    1.0
    """
    img = as_image(color, "color")
    shape = img.shape[:2]
    deferred = []
    ao = _check_aovs(aovs, shape, deferred=deferred)
    m = _frame_mask(mask, ao, shape)
    # Validated above (the metrics need not rescan for NaN), except the AOVs'
    # NaN scan: it runs beside the metrics (NaN there cannot break them, the
    # samples are only ranked) and its error, if any, is raised first.
    with inputs_checked(), _Lane(bool(parallel)) as lane:
        return _frame_metrics(img, ao, m, max_samples, rng, lane, deferred)


#: DoG scales of ``hf`` and ``dog_energy`` (:func:`dog_map` defaults); the first
#: is also the structure tensor's pre-blur (:func:`stroke_orientation` default).
_DOG_SIGMAS = (1.0, 1.6)
#: Integration scale of the structure tensor (:func:`stroke_orientation` default).
_RHO = 3.0


def _gaussian(a, sigma, border=cv2.BORDER_CONSTANT):
    return cv2.GaussianBlur(a, (0, 0), sigma, borderType=border)


def _mask_denominators(mf, sigmas):
    """The masked Gaussians' denominators, ready to divide by: inf outside the mask.

    ``num / den`` is then :func:`normalised`'s result in one pass: the same
    quotient inside (den floored at 1e-6 as there) and exactly 0 outside.
    """
    # den / mf: den itself inside (mf = 1, exact), +inf outside (mf = 0, den > 0).
    return [cv2.divide(cv2.max(_gaussian(mf, sigma), 1e-6), mf) for sigma in sigmas]


def _tone_metrics(lum_in, n, lum_s) -> dict[str, float]:
    """Luma statistics; ``lum_in`` is the luma times the mask (0 outside), ``n`` the count."""
    out = {}
    # Sums of an array that is 0 outside the mask: what cv2.meanStdDev(lum, mask)
    # computes (double sums, var = E[x^2] - mean^2), without its slow masked path.
    mean = cv2.sumElems(lum_in)[0] / n
    var = cv2.norm(lum_in, cv2.NORM_L2SQR) / n - mean * mean
    out["luma_mean"], out["luma_std"] = float(mean), float(np.sqrt(max(var, 0.0)))
    for q, p in zip((5, 50, 95), np.percentile(lum_s, (5, 50, 95)), strict=True):
        out[f"luma_p{q}"] = float(p)
    out["tone_levels"] = float(tone_levels(lum_s[None, :]))
    return out


def _edge_metrics(lum, m, rim1) -> dict[str, float]:
    """Edge density and Laplacian variance; ``rim1`` is ``erode(m, 1)``."""
    inner = _interior(m)
    edges = edge_map(lum)
    return {
        "edge_density": float(np.count_nonzero(edges & inner) / np.count_nonzero(inner)),
        "laplacian_var": _laplacian_var(lum, laplacian_support(m, rim1)),
    }


def _dot_metrics(lum, m) -> dict[str, float]:
    dots = dot_stats(lum, mask=m)
    return {
        "dot_count": dots["count"],
        "dot_density": dots["density"],
        "dot_mean_area": dots["mean_area"],
        "dot_min_distance": dots["min_distance"],
        "dot_lf_ratio": dots["low_frequency_ratio"],
    }


def _colour_metrics(img, alpha, m, m8, n, rows, cols) -> dict[str, float]:
    out = {}
    if alpha is not None:
        out["alpha_mean"] = float(cv2.mean(alpha, mask=m8)[0])
        out["alpha_coverage"] = float(np.count_nonzero((alpha > 0.5) & m) / n)
    if img.ndim == 3 and img.shape[2] >= 3:
        out["mean_chroma"] = mean_chroma(img[rows, cols][None])
    return out


def _sample_ranks(fields, alpha, m, rows, cols, lum, index, count):
    """Centred ranks of ``fields``, the alpha and ``ink`` at the sampled pixels."""
    fields = dict(fields)
    if alpha is not None:
        fields["alpha"] = alpha[rows, cols]
    fields["ink"] = masked_mean_at(lum < 0.5, m, index, count)
    return {k: _centred_ranks(v) for k, v in fields.items()}


def _driver_ranks(ao, drivers, rows, cols):
    """Centred ranks of each AOV driver at the sampled pixels."""
    out = {}
    for k in drivers:
        # angle = acos(n_z) falls as n_z rises: -n_z has the same ranks, without the acos.
        v = -ao["normal"][rows, cols, 2] if k == "angle" else ao[k][rows, cols]
        out[k] = _centred_ranks(v)
    return out


def _frame_metrics(img, ao, m, max_samples, rng, lane, deferred=()) -> dict[str, float]:
    covered = np.count_nonzero(m) / m.size
    # Work on the mask's bounding box (plus a margin wider than every filter):
    # the same numbers, without filtering empty background.
    box = _crop_box(m)
    img, m = img[box], np.ascontiguousarray(m[box])
    ao = {k: v[box] for k, v in ao.items()}
    m8 = m.view(np.uint8)
    mm = None if m.all() else m
    mf = m.astype(np.float32)
    lum = luma(img)
    # The mask less a 1 px rim: the Laplacian's support and the tensor's gradients.
    rim1 = erode(m, 1)

    # Second lane, in this order: the mask's blurs (the DoG below waits for
    # them), the AOVs' NaN scan, then every metric that needs no Gaussian.
    # This (main) lane does the DoG and the structure tensor, then helps.
    dens = None if mm is None else lane.submit(_mask_denominators, mf, _DOG_SIGMAS)
    scan = lane.submit(_scan_all, deferred) if deferred else None
    edges = lane.submit(_edge_metrics, lum, m, rim1)
    dots = lane.submit(_dot_metrics, lum, m)

    lum_in = lum if mm is None else cv2.multiply(lum, mf)  # 0 outside the mask
    flat = np.flatnonzero(m)
    pick = sample_indices(flat.size, max_samples, rng)
    sample = flat if pick is None else flat[pick]
    rows, cols = np.divmod(sample, m.shape[1])
    lum_s = lum.ravel()[sample]
    alpha = _alpha_of(img, ao)
    drivers = [k for k in DRIVERS if k in ao or (k == "angle" and "normal" in ao)]
    index = count = None
    if drivers:  # the 9 px boxes at the samples, for hf (main lane) and ink
        index = box_index(rows, cols, LOCAL_WINDOW, m.shape)
        count = masked_count_at(m, index)
    tasks = [
        edges,
        dots,
        lane.submit(_tone_metrics, lum_in, flat.size, lum_s),
        lane.submit(_local_contrast_at, lum, m, rows, cols, 15, lum_in),
        lane.submit(_colour_metrics, img, alpha, m, m8, flat.size, rows, cols),
    ]
    if drivers:
        ranks = [
            lane.submit(_sample_ranks, {"luma": lum_s}, alpha, m, rows, cols, lum, index, count),
            lane.submit(_driver_ranks, ao, drivers, rows, cols),
        ]
    try:
        out, hf_rank = _main_lane(lum, lum_in, m, mf, mm, rim1, flat.size, dens, index, count)
        lane.steal()
    except Exception:
        if scan is not None:
            scan.result()  # a NaN in an AOV is the error to report
        raise
    if scan is not None:
        scan.result()
    out = {"pixels": float(flat.size), "covered_fraction": covered, **out}
    # = local_contrast(lum, mask=m, max_samples, rng): the report's subset is that draw.
    edges, dots, tone, contrast, colour = (t.result() for t in tasks)
    out.update(tone, local_contrast=contrast, **edges, **dots, **colour)
    if drivers:
        r = {**ranks[0].result(), **ranks[1].result(), "hf": hf_rank}
        quantities = [q for q in ("luma", "alpha", "hf", "ink") if q in r]
        # Already the subset `spearman(..., mask=m, max_samples, rng)` would draw.
        for q in quantities:
            for k in drivers:
                out[f"rho_{q}_{k}"] = rank_rho(r[q], r[k])
    return _ordered(out)


def _main_lane(lum, lum_in, m, mf, mm, rim1, n, dens, index, count):
    """DoG energy, the sampled ``hf`` ranks and the structure tensor's numbers."""
    sig1, sig2 = _DOG_SIGMAS
    # One pair of masked Gaussians serves the DoG (dog_map(lum, mask=mm)) and,
    # the first of them, the structure tensor's pre-blur (stroke_orientation).
    if mm is None:
        g1 = _gaussian(lum, sig1, cv2.BORDER_REFLECT)
        g2 = _gaussian(lum, sig2, cv2.BORDER_REFLECT)
        inside = None
    else:
        n1, n2 = _gaussian(lum_in, sig1), _gaussian(lum_in, sig2)
        d1, d2 = dens.result()
        g1, g2 = cv2.divide(n1, d1), cv2.divide(n2, d2)
        # The tensor's own erosion of the mask (no fallback to the whole mask).
        inside = rim1.astype(np.float32)
    dog = cv2.subtract(g1, g2)
    out = {"dog_energy": _mean_square(dog, n)}  # = dog_energy(lum, mask=m)
    hf_rank = None
    if index is not None:
        # The local maps at the sampled pixels only (integral images): the values
        # local_maps gives there, without filtering the whole frame.
        # dog is exactly 0 outside the mask: its square needs no masking.
        hf = masked_mean_at(cv2.multiply(dog, dog), m, index, count, masked=True)
        hf_rank = _centred_ranks(hf)
    jxx, jxy, jyy = (integrate(j, _RHO) for j in _gradient_products(g1, inside))
    out.update(_summary(jxx, jxy, jyy, m))  # = stroke_orientation(lum, mask=m)
    return out, hf_rank


#: Key order of a report (as before the metrics were split between lanes).
_ORDER = (
    "pixels covered_fraction luma_mean luma_std luma_p5 luma_p50 luma_p95 tone_levels "
    "local_contrast edge_density laplacian_var dog_energy orientation coherence "
    "local_coherence dot_count dot_density dot_mean_area dot_min_distance dot_lf_ratio "
    "alpha_mean alpha_coverage mean_chroma"
).split()


def _ordered(out: dict) -> dict:
    head = {k: out[k] for k in _ORDER if k in out}
    head.update((k, v) for k, v in out.items() if k not in head)
    return head


def response_curves(color, aovs, *, mask=None, bins: int = 12):
    """Each local quantity binned by each AOV present: the data behind ``--plot``.

    Returns
    -------
    dict
        ``{(quantity, aov): (bin_centres, mean, counts)}`` for quantity in
        :func:`local_maps` and aov in depth, angle, D, x (those present),
        over ``mask`` (default the coverage AOV); see :func:`response_curve`.

    Examples
    --------
    >>> import numpy as np
    >>> ramp = np.tile(np.linspace(0, 1, 32, dtype=np.float32)[None, :, None], (8, 1, 3))
    >>> curves = response_curves(ramp, {"x": ramp[..., 0]}, bins=4)
    >>> centres, mean, counts = curves[("luma", "x")]
    >>> bool(np.all(np.diff(mean) > 0))
    True
    """
    img = as_image(color, "color")
    ao = _check_aovs(aovs, img.shape[:2])
    m = _frame_mask(mask, ao, img.shape[:2])
    lum = luma(img)
    maps = _local_maps(img, lum, ao, m)
    if "normal" in ao:
        ao["angle"] = view_angle(ao["normal"])
    out = {}
    for k in DRIVERS:
        if k in ao:
            for q, vals in maps.items():
                out[(q, k)] = response_curve(vals, ao[k], mask=m, bins=bins)
    return out
