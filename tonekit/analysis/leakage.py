"""Hidden-surface leakage: how far a render differs from its front-surface-only reference."""

from __future__ import annotations

import numpy as np

from ._validate import AnalysisError, as_image, as_mask, check_number


def _premultiplied(img: np.ndarray) -> np.ndarray:
    if img.ndim == 2:
        return img[..., None]
    if img.shape[2] == 4:
        return np.concatenate([img[..., :3] * img[..., 3:], img[..., 3:]], axis=-1)
    return img


def leakage_map(render, reference) -> np.ndarray:
    """Per-pixel difference ``max_c |render_c - reference_c|`` of premultiplied RGBA.

    Colour is premultiplied by alpha before differencing, so colour under
    alpha = 0 (invisible) does not count, and the alpha difference is a
    channel of its own.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((2, 2, 4), np.float32); b = a.copy(); b[0, 0] = 0.5
    >>> leakage_map(a, b).tolist()
    [[0.5, 0.0], [0.0, 0.0]]
    """
    r = as_image(render, "render")
    q = as_image(reference, "reference")
    if r.shape != q.shape:
        raise AnalysisError(f"reference: expected the render's shape {r.shape}, got {q.shape}")
    diff = np.abs(_premultiplied(r) - _premultiplied(q))
    return diff.max(axis=-1)


def hidden_surface_leakage(
    render, reference, *, mask=None, tol: float = 2.0 / 255.0
) -> dict[str, float]:
    """Leakage of hidden surfaces: where ``render`` differs from a front-surface-only reference.

    ``reference`` is the same view rendered so that only the nearest surface
    is blended over the background (the renderer's ``alpha="front"``); a
    naive blend that lets back faces show through differs from it exactly
    where hidden surfaces leak. With ``d = leakage_map(render, reference)``
    and M the mask (pass the ``coverage`` AOV):

    - ``fraction``: share of M where ``d > tol``;
    - ``mean_magnitude``: mean of d over those leaking pixels (0 if none);
    - ``mean_difference``: mean of d over all of M;
    - ``max``: the largest d in M.

    ``tol`` (default 2/255) absorbs 8-bit rounding and sampling noise.

    Examples
    --------
    >>> import numpy as np
    >>> ref = np.full((4, 4, 4), 0.5, np.float32)
    >>> naive = ref.copy(); naive[0, :, :3] = 0.9  # one leaking row
    >>> hidden_surface_leakage(naive, ref)["fraction"]
    0.25
    """
    d = leakage_map(render, reference)
    m = as_mask(mask, d.shape)
    tol = check_number(tol, "tol", low=0)
    dm = d[m].astype(np.float64)
    leak = dm > tol
    return {
        "fraction": float(np.count_nonzero(leak) / dm.size),
        "mean_magnitude": float(dm[leak].mean()) if leak.any() else 0.0,
        "mean_difference": float(dm.mean()),
        "max": float(dm.max()),
    }
