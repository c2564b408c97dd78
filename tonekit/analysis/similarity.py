"""Colour similarity to a reference: chroma SSIM, hue histograms, chroma strength.

Chroma is measured in CIELAB (``skimage.color.rgb2lab`` of the sRGB
colour): a* and b* carry colour independent of the tone that shading
changes, so a shaded render can be compared with a flat model texture.
"""

from __future__ import annotations

import cv2
import numpy as np
from skimage.color import rgb2lab
from skimage.metrics import structural_similarity

from ._validate import AnalysisError, as_image, as_mask, check_number

#: Nominal span of CIELAB a* / b* for everyday colours, the SSIM data range.
CHROMA_RANGE = 100.0


def _rgb(image, name):
    img = as_image(image, name, allow_2d=False)
    if img.shape[2] < 3:
        raise AnalysisError(f"{name}: expected RGB or RGBA colour, got shape {img.shape}")
    return np.clip(img[..., :3], 0.0, 1.0)


def _lab(image, name):
    return rgb2lab(_rgb(image, name)).astype(np.float32)


def sample_texture(texture, uv, *, flip_v: bool = True, wrap: bool = True) -> np.ndarray:
    """Look a texture up at per-pixel UVs (the renderer's ``uv`` AOV), bilinear.

    Gives the model texture as the camera sees it, the reference for
    :func:`chroma_ssim` on a render.

    Parameters
    ----------
    texture : array (h, w, C)
        The texture image, row 0 = top.
    uv : array (H, W, 2)
        Texture coordinates; u = 0 at the left edge, 1 at the right.
    flip_v : bool
        v = 0 is the *bottom* row of the image (OBJ / OpenGL convention).
    wrap : bool
        Repeat outside [0, 1] (else clamp to the edge).

    Examples
    --------
    >>> import numpy as np
    >>> tex = np.zeros((2, 2, 3), np.float32); tex[1, :, 0] = 1  # red bottom row
    >>> uv = np.full((1, 1, 2), 0.25, np.float32)  # near the bottom-left texel
    >>> sample_texture(tex, uv)[0, 0].tolist()
    [1.0, 0.0, 0.0]
    """
    tex = as_image(texture, "texture")
    uv = as_image(uv, "uv", allow_2d=False)
    if uv.shape[2] != 2:
        raise AnalysisError(f"uv: expected (H, W, 2), got shape {uv.shape}")
    th, tw = tex.shape[:2]
    map_x = uv[..., 0] * tw - 0.5
    v = 1.0 - uv[..., 1] if flip_v else uv[..., 1]
    map_y = v * th - 0.5
    border = cv2.BORDER_WRAP if wrap else cv2.BORDER_REPLICATE
    out = cv2.remap(
        tex, map_x.astype(np.float32), map_y.astype(np.float32), cv2.INTER_LINEAR, borderMode=border
    )
    return out.reshape(uv.shape[:2] + tex.shape[2:])


def chroma_ssim(image, reference, *, mask=None, win_size: int = 7) -> float:
    """Structural similarity of the chroma (CIELAB a*, b*) of ``image`` and ``reference``.

    The mean of the two channels' SSIM maps over the masked pixels, in
    [-1, 1]: 1 when the colour pattern matches, about 0 when one is grey
    and the other coloured. ``data_range`` is :data:`CHROMA_RANGE`.

    Parameters
    ----------
    image, reference : array (H, W, 3 or 4)
        sRGB colour of the same size (for a render, build the reference
        with :func:`sample_texture` from the ``uv`` AOV).
    mask : array of bool (H, W), optional
    win_size : int
        Odd SSIM window size in pixels.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> tex = rng.random((32, 32, 3)).astype(np.float32)
    >>> round(chroma_ssim(tex, tex), 6)
    1.0
    """
    a = _lab(image, "image")
    b = _lab(reference, "reference")
    if a.shape != b.shape:
        raise AnalysisError(
            f"reference: expected the image's size {a.shape[:2]}, got {b.shape[:2]} "
            "(resample it, e.g. with sample_texture from the uv AOV)"
        )
    m = as_mask(mask, a.shape[:2])
    win_size = check_number(win_size, "win_size", low=3, integer=True)
    if win_size % 2 == 0 or win_size > min(a.shape[:2]):
        raise AnalysisError(
            f"win_size: expected an odd size <= the image's smaller side "
            f"({min(a.shape[:2])}), got {win_size}"
        )
    maps = []
    for c in (1, 2):
        _, smap = structural_similarity(
            a[..., c], b[..., c], data_range=CHROMA_RANGE, win_size=win_size, full=True
        )
        maps.append(smap[m].mean())
    return float(np.mean(maps))


def mean_chroma(image, *, mask=None) -> float:
    """Mean CIELAB chroma ``sqrt(a*^2 + b*^2)`` over the masked pixels (0 for grey).

    Examples
    --------
    >>> import numpy as np
    >>> mean_chroma(np.full((2, 2, 3), 0.5, np.float32)) < 0.01
    True
    """
    lab = _lab(image, "image")
    m = as_mask(mask, lab.shape[:2])
    return float(np.hypot(lab[..., 1], lab[..., 2])[m].mean())


def _hue_hist(lab, m, bins, min_chroma):
    chroma = np.hypot(lab[..., 1], lab[..., 2])
    sel = m & (chroma >= min_chroma)
    if not sel.any():
        return None
    hue = np.mod(np.arctan2(lab[..., 2][sel], lab[..., 1][sel]), 2 * np.pi)
    idx = np.minimum((hue / (2 * np.pi) * bins).astype(np.intp), bins - 1)
    h = np.bincount(idx, weights=chroma[sel], minlength=bins)
    # Circular [1, 2, 1] smoothing: a hue on a bin edge counts on both sides.
    h = 0.5 * h + 0.25 * (np.roll(h, 1) + np.roll(h, -1))
    return h / h.sum()


def hue_histogram_distance(
    image, reference, *, mask=None, reference_mask=None, bins: int = 36, min_chroma: float = 5.0
) -> float:
    """Hellinger distance between the chroma-weighted hue histograms of two images.

    Pixels with CIELAB chroma below ``min_chroma`` (greys) are left out;
    the rest vote for their hue, weighted by chroma. The images need not be
    the same size. 0 = the same hue distribution, 1 = disjoint. If exactly
    one image has no coloured pixels the distance is 1; if neither has, 0.

    Examples
    --------
    >>> import numpy as np
    >>> red = np.zeros((4, 4, 3), np.float32); red[..., 0] = 1
    >>> blue = np.zeros((4, 4, 3), np.float32); blue[..., 2] = 1
    >>> hue_histogram_distance(red, red), round(hue_histogram_distance(red, blue), 3)
    (0.0, 1.0)
    """
    a = _lab(image, "image")
    b = _lab(reference, "reference")
    ma = as_mask(mask, a.shape[:2])
    mb = as_mask(reference_mask, b.shape[:2], "reference_mask")
    bins = check_number(bins, "bins", low=4, integer=True)
    min_chroma = check_number(min_chroma, "min_chroma", low=0)
    ha = _hue_hist(a, ma, bins, min_chroma)
    hb = _hue_hist(b, mb, bins, min_chroma)
    if ha is None or hb is None:
        return 0.0 if ha is None and hb is None else 1.0
    bc = np.sum(np.sqrt(ha * hb))
    return float(np.sqrt(max(0.0, 1.0 - bc)))
