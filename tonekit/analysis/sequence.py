"""Frame sequences ``(F, H, W[, C])``: coverage over time, flicker and the shape of holes."""

from __future__ import annotations

import cv2
import numpy as np

from ._validate import AnalysisError, as_frames, as_mask, check_number
from .alpha import alpha_channel
from .edges import to_u8
from .tone import luma


def _masks(mask, frames: np.ndarray, name: str = "mask") -> list[np.ndarray]:
    """One (H, W) bool mask per frame from None, an (H, W) or an (F, H, W) mask."""
    f, h, w = frames.shape[:3]
    if mask is not None and np.ndim(mask) == 3 and np.shape(mask)[0] == f and f > 1:
        return [as_mask(mask[i], (h, w), f"{name}[{i}]") for i in range(f)]
    m = as_mask(mask, (h, w), name)
    return [m] * f


def _alphas(frames: np.ndarray) -> np.ndarray:
    if frames.ndim == 3:
        return frames
    return np.stack([alpha_channel(fr, "frames") for fr in frames])


def covered_fraction(frames, *, mask=None, threshold: float = 0.5) -> np.ndarray:
    """Per frame, the fraction of the masked pixels with alpha above ``threshold``.

    ``frames`` is ``(F, H, W)`` alpha (or coverage) or ``(F, H, W, 2|4)``
    colour with alpha; ``mask`` is ``(H, W)`` for every frame or ``(F, H, W)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((3, 4, 4), np.float32); a[1, :2] = 1; a[2] = 1
    >>> covered_fraction(a).tolist()
    [0.0, 0.5, 1.0]
    """
    fr = as_frames(frames)
    threshold = check_number(threshold, "threshold", low=0, high=1)
    alphas = _alphas(fr)
    masks = _masks(mask, fr)
    return np.array(
        [
            np.count_nonzero((a > threshold) & m) / np.count_nonzero(m)
            for a, m in zip(alphas, masks, strict=True)
        ]
    )


def _warp_to(prev: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """``prev`` moved onto ``nxt`` along Farneback optical flow."""
    # Flow from nxt to prev: nxt(p) ~ prev(p + flow(p)). Farneback wants 8-bit.
    flow = cv2.calcOpticalFlowFarneback(to_u8(nxt), to_u8(prev), None, 0.5, 3, 15, 3, 5, 1.2, 0)
    h, w = nxt.shape
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    return cv2.remap(
        prev,
        gx + flow[..., 0],
        gy + flow[..., 1],
        cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_REPLICATE,
    )


def flicker(frames, *, mask=None, flow: bool = False) -> np.ndarray:
    """Mean absolute luma difference between consecutive frames, ``(F - 1,)``.

    Parameters
    ----------
    frames : array (F, H, W) or (F, H, W, C)
        A scalar field per frame, or colour (its luma is used).
    mask : array of bool, (H, W) or (F, H, W), optional
        Pixels to average over (the later frame's mask for each pair).
    flow : bool
        Compensate motion first: warp the earlier frame onto the later one
        with Farneback optical flow (``cv2.calcOpticalFlowFarneback``), so a
        moving camera or object does not count as flicker.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.zeros((3, 4, 4), np.float32); f[1] = 0.5
    >>> flicker(f).tolist()
    [0.5, 0.5]
    """
    fr = as_frames(frames)
    if fr.shape[0] < 2:
        raise AnalysisError(f"frames: expected at least 2 frames, got {fr.shape[0]}")
    masks = _masks(mask, fr)
    lum = fr if fr.ndim == 3 else np.stack([luma(f) for f in fr])
    out = []
    for i in range(1, len(lum)):
        prev = _warp_to(lum[i - 1], lum[i]) if flow else lum[i - 1]
        out.append(float(np.abs(lum[i] - prev)[masks[i]].mean()))
    return np.array(out)


def hole_coherence(
    image, *, mask=None, threshold: float = 0.5, min_area: int = 16
) -> dict[str, float]:
    """How holes (alpha at or below ``threshold`` inside ``mask``) are shaped: blobs or specks.

    Holes are 8-connected components of the hole pixels.

    Returns
    -------
    dict
        ``hole_fraction`` (hole pixels over masked pixels), ``holes`` (their
        number), ``mean_hole_area`` (pixels per hole; 0 without holes) and
        ``large_fraction``: the share of hole pixels in holes of at least
        ``min_area`` pixels: near 1 for coherent blobs, near 0 for salt and
        pepper (NaN without holes); ``boundary_fraction``: the share of hole
        pixels on a hole's outline (a covered 4-neighbour): low for blobs
        (about 2 / radius), near 1 for speckles. Unlike the component
        measures it stays high for dense salt and pepper, whose holes join
        into one big component once they cover about 40 % of the mask.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.ones((32, 32), np.float32); a[4:12, 4:12] = 0  # one 64 px hole
    >>> r = hole_coherence(a); r["holes"], r["large_fraction"]
    (1.0, 1.0)
    """
    a = alpha_channel(image)
    m = as_mask(mask, a.shape)
    threshold = check_number(threshold, "threshold", low=0, high=1)
    min_area = check_number(min_area, "min_area", low=1, integer=True)
    holes = (a <= threshold) & m
    n_hole = int(np.count_nonzero(holes))
    out = {
        "hole_fraction": n_hole / float(np.count_nonzero(m)),
        "holes": 0.0,
        "mean_hole_area": 0.0,
        "large_fraction": float("nan"),
        "boundary_fraction": float("nan"),
    }
    if n_hole:
        # Hole pixels with a covered 4-neighbour (inside the mask): the outline.
        covered = (~holes & m).view(np.uint8)
        cross = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)
        near = cv2.dilate(covered, cross, borderType=cv2.BORDER_CONSTANT, borderValue=0) > 0
        out["boundary_fraction"] = float(np.count_nonzero(near & holes) / n_hole)
        n, _, stats, _ = cv2.connectedComponentsWithStats(holes.view(np.uint8), connectivity=8)
        areas = stats[1:, cv2.CC_STAT_AREA]
        out["holes"] = float(n - 1)
        out["mean_hole_area"] = float(areas.mean())
        out["large_fraction"] = float(areas[areas >= min_area].sum() / n_hole)
    return out


def sequence_report(
    frames, *, mask=None, threshold: float = 0.5, min_area: int = 16, flow: bool = False
) -> dict[str, float]:
    """Named metrics of a sequence: coverage sweep, flicker and hole coherence.

    Returns
    -------
    dict
        ``frames``; ``covered_min``, ``covered_max``, ``covered_range``
        (of :func:`covered_fraction`); ``flicker`` (mean of
        :func:`flicker`); ``hole_mean_area`` and ``hole_large_fraction``
        (:func:`hole_coherence` pooled over frames, weighted by hole pixels).
        Alpha metrics need alpha: ``(F, H, W)`` frames are taken as alpha.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.ones((4, 8, 8), np.float32); a[1:, :4] = 0
    >>> sequence_report(a)["covered_range"]
    0.5
    """
    fr = as_frames(frames)
    cov = covered_fraction(fr, mask=mask, threshold=threshold)
    masks = _masks(mask, fr)
    alphas = _alphas(fr)
    holes = [
        hole_coherence(a, mask=m, threshold=threshold, min_area=min_area)
        for a, m in zip(alphas, masks, strict=True)
    ]
    hole_px = np.array(
        [h["hole_fraction"] * np.count_nonzero(m) for h, m in zip(holes, masks, strict=True)]
    )
    n_holes = np.array([h["holes"] for h in holes])
    total = hole_px.sum()

    def pooled(key):
        vals = np.array([0.0 if np.isnan(h[key]) else h[key] for h in holes])
        return float((vals * hole_px).sum() / total) if total else float("nan")

    return {
        "frames": float(len(fr)),
        "covered_min": float(cov.min()),
        "covered_max": float(cov.max()),
        "covered_range": float(cov.max() - cov.min()),
        "flicker": float(flicker(fr, mask=mask, flow=flow).mean()) if len(fr) > 1 else 0.0,
        "hole_mean_area": float(total / n_holes.sum()) if n_holes.sum() else 0.0,
        "hole_large_fraction": pooled("large_fraction"),
        "hole_boundary_fraction": pooled("boundary_fraction"),
    }
