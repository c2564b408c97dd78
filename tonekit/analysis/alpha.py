"""Alpha: coverage and mean opacity."""

from __future__ import annotations

import numpy as np

from ._validate import AnalysisError, as_image, as_mask, check_number


def alpha_channel(image, name: str = "image") -> np.ndarray:
    """The alpha of ``image``: channel 4 of RGBA, channel 2 of grey+alpha, or an ``(H, W)`` alpha.

    Examples
    --------
    >>> import numpy as np
    >>> float(alpha_channel(np.full((2, 2, 4), 0.5, np.float32)).mean())
    0.5
    """
    img = as_image(image, name)
    if img.ndim == 2:
        return img
    if img.shape[2] in (2, 4):
        return img[..., -1]
    raise AnalysisError(
        f"{name}: expected an alpha channel (C = 2 or 4, or an (H, W) alpha), got shape {img.shape}"
    )


def alpha_coverage(image, *, mask=None, threshold: float = 0.5) -> float:
    """Fraction of the masked pixels whose alpha exceeds ``threshold``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((4, 4), np.float32); a[:, :1] = 1
    >>> alpha_coverage(a)
    0.25
    """
    a = alpha_channel(image)
    m = as_mask(mask, a.shape)
    threshold = check_number(threshold, "threshold", low=0, high=1)
    return float(np.count_nonzero((a > threshold) & m) / np.count_nonzero(m))


def mean_alpha(image, *, mask=None) -> float:
    """Mean alpha over the masked pixels.

    Examples
    --------
    >>> import numpy as np
    >>> mean_alpha(np.full((3, 3), 0.25, np.float32))
    0.25
    """
    a = alpha_channel(image)
    m = as_mask(mask, a.shape)
    return float(a[m].astype(np.float64).mean())
