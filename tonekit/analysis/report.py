"""Whole-frame reports: every metric of a render (colour + AOVs) by name."""

from __future__ import annotations

import cv2
import numpy as np

from ._filters import erode, masked_box, masked_box_at
from ._validate import AnalysisError, as_image, as_mask, inputs_checked, sample_indices
from .alpha import alpha_channel
from .correlation import MAX_SAMPLES, rank_correlations, response_curve
from .dots import dot_stats
from .edges import dog_map, edge_map, laplacian_variance
from .orientation import stroke_orientation
from .similarity import mean_chroma
from .tone import local_contrast, luma, tone_levels

#: The renderer's vector AOVs and their channel counts (renderer_api.md); the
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


def _check_aovs(aovs, shape) -> dict[str, np.ndarray]:
    if aovs is None:
        return {}
    if not isinstance(aovs, dict):
        raise AnalysisError(f"aovs: expected a dict of name -> array, got {type(aovs).__name__}")
    out = {}
    for k, v in aovs.items():
        arr = as_image(v, f"aovs[{k!r}]")
        want = VECTOR_AOVS.get(k)
        if want is not None and (arr.ndim != 3 or arr.shape[2] != want):
            raise AnalysisError(f"aovs[{k!r}]: expected (H, W, {want}), got shape {arr.shape}")
        if want is None and arr.ndim == 3:
            if arr.shape[2] != 1:
                continue  # an unknown multi-channel AOV: nothing here measures it
            arr = arr[..., 0]
        if arr.shape[:2] != tuple(shape):
            raise AnalysisError(
                f"aovs[{k!r}]: expected the colour's size {tuple(shape)}, got {arr.shape[:2]}"
            )
        out[k] = arr
    return out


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


def frame_report(
    color, aovs=None, *, mask=None, max_samples: int = MAX_SAMPLES, rng=0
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
    ao = _check_aovs(aovs, shape)
    m = _frame_mask(mask, ao, shape)
    with inputs_checked():  # validated above: the metrics need not rescan for NaN
        return _frame_metrics(img, ao, m, max_samples, rng)


def _frame_metrics(img, ao, m, max_samples, rng) -> dict[str, float]:
    covered = np.count_nonzero(m) / m.size
    # Work on the mask's bounding box (plus a margin wider than every filter):
    # the same numbers, without filtering empty background.
    box = _crop_box(m)
    img, m = img[box], np.ascontiguousarray(m[box])
    ao = {k: v[box] for k, v in ao.items()}
    m8 = m.view(np.uint8)
    inner = _interior(m)
    mm = None if m.all() else m
    lum = luma(img)
    flat = np.flatnonzero(m)
    pick = sample_indices(flat.size, max_samples, rng)
    sample = flat if pick is None else flat[pick]
    lum_s = lum.ravel()[sample]

    out: dict[str, float] = {"pixels": float(flat.size), "covered_fraction": covered}
    mean, std = cv2.meanStdDev(lum, mask=m8)
    out["luma_mean"], out["luma_std"] = float(mean[0, 0]), float(std[0, 0])
    for q, p in zip((5, 50, 95), np.percentile(lum_s, (5, 50, 95)), strict=True):
        out[f"luma_p{q}"] = float(p)
    out["tone_levels"] = float(tone_levels(lum_s[None, :]))
    out["local_contrast"] = local_contrast(lum, mask=m, max_samples=max_samples, rng=rng)

    out["edge_density"] = float(np.count_nonzero(edge_map(lum) & inner) / np.count_nonzero(inner))
    out["laplacian_var"] = laplacian_variance(lum, mask=m)
    dog = dog_map(lum, mask=mm)
    mean, std = cv2.meanStdDev(dog, mask=m8)  # = dog_energy(lum, mask=m), sharing the map
    out["dog_energy"] = float(mean[0, 0]) ** 2 + float(std[0, 0]) ** 2
    orient = stroke_orientation(lum, mask=m)
    out["orientation"] = orient["orientation"]
    out["coherence"] = orient["coherence"]
    out["local_coherence"] = orient["local_coherence"]

    dots = dot_stats(lum, mask=m)
    out["dot_count"] = dots["count"]
    out["dot_density"] = dots["density"]
    out["dot_mean_area"] = dots["mean_area"]
    out["dot_min_distance"] = dots["min_distance"]
    out["dot_lf_ratio"] = dots["low_frequency_ratio"]

    alpha = _alpha_of(img, ao)
    if alpha is not None:
        out["alpha_mean"] = float(cv2.mean(alpha, mask=m8)[0])
        out["alpha_coverage"] = float(np.count_nonzero((alpha > 0.5) & m) / flat.size)
    rows, cols = np.divmod(sample, m.shape[1])
    if img.ndim == 3 and img.shape[2] >= 3:
        out["mean_chroma"] = mean_chroma(img[rows, cols][None])

    drivers = [k for k in DRIVERS if k in ao or (k == "angle" and "normal" in ao)]
    if drivers:
        # The local maps at the sampled pixels only (integral images): the values
        # local_maps gives there, without filtering the whole frame.
        fields = {"luma": lum_s}
        if alpha is not None:
            fields["alpha"] = alpha[rows, cols]
        fields.update(
            masked_box_at({"hf": dog * dog, "ink": lum < 0.5}, m, rows, cols, LOCAL_WINDOW)
        )
        quantities = list(fields)
        for k in drivers:
            # angle = acos(n_z) falls as n_z rises: -n_z has the same ranks, without the acos.
            fields[k] = -ao["normal"][rows, cols, 2] if k == "angle" else ao[k][rows, cols]
        pairs = [(q, k) for q in quantities for k in drivers]
        # Already the subset `spearman(..., mask=m, max_samples, rng)` would draw.
        rows_1 = {n: v[None, :] for n, v in fields.items()}
        rhos = rank_correlations(rows_1, pairs, max_samples=None)
        for (q, k), rho in rhos.items():
            out[f"rho_{q}_{k}"] = rho
    return out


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
