"""Loading tone-detail textures from files into the toolkit's texture contract."""

from __future__ import annotations

import numpy as np

from tonekit.errors import ImageIOError

from .images import DEFAULT_MAX_PIXELS, read_frames, read_image


def as_tone_texture(image: np.ndarray, *, detail_at: str = "top") -> np.ndarray:
    """Turn an ``(H, W, C)`` image (C = 1..4) into an ``(H, W, 4)`` tone texture.

    Grey becomes RGB, a missing alpha becomes opaque. ``detail_at='bottom'``
    flips rows so that full detail ends up in row 0 (README, "Conventions"), as needed for
    textures from jot-lib and the X-Toon authors' code.
    """
    if detail_at not in ("top", "bottom"):
        raise ImageIOError(f"detail_at: expected 'top' or 'bottom', got {detail_at!r}")
    img = np.asarray(image, dtype=np.float32)
    if img.ndim == 2:
        img = img[..., None]
    c = img.shape[-1]
    if c not in (1, 2, 3, 4):
        raise ImageIOError(f"image: expected 1 to 4 channels, got {c}")
    rgb = np.repeat(img[..., :1], 3, axis=-1) if c in (1, 2) else img[..., :3]
    alpha = img[..., -1:] if c in (2, 4) else np.ones_like(img[..., :1])
    tex = np.concatenate([rgb, alpha], axis=-1)
    if detail_at == "bottom":
        tex = tex[::-1]
    return np.ascontiguousarray(np.clip(tex, 0.0, 1.0), dtype=np.float32)


def load_tone_texture(
    path, *, detail_at: str = "top", rows: int = 64, max_pixels: int = DEFAULT_MAX_PIXELS
) -> np.ndarray:
    """Load a tone-detail texture as ``(H, W, 4)`` float32 sRGB, straight alpha.

    Parameters
    ----------
    path : str or Path
        Grey, grey+alpha, RGB or RGBA image. A file one pixel high is a 1D toon
        ramp and becomes a 2D texture of ``rows`` identical rows (every detail
        level the same).
    detail_at : {'top', 'bottom'}
        Where the file keeps full detail. tonekit puts it in row 0 ('top');
        jot-lib and the X-Toon authors' textures put it at the bottom.
    rows : int
        Height given to a 1D ramp.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from tonekit.io import write_image
    >>> p = os.path.join(tempfile.mkdtemp(), "ramp.png")
    >>> write_image(p, np.linspace(0, 1, 8, dtype=np.float32)[None, :, None])
    >>> load_tone_texture(p, rows=4).shape
    (4, 8, 4)
    """
    if not isinstance(rows, int) or isinstance(rows, bool) or rows < 1:
        raise ImageIOError(f"rows: expected an integer >= 1, got {rows!r}")
    img = read_image(path, max_pixels=max_pixels)
    if img.shape[0] == 1:
        img = np.repeat(img, rows, axis=0)
    return as_tone_texture(img, detail_at=detail_at)


def load_tone_sequence(path, *, detail_at: str = "top", max_pixels: int = DEFAULT_MAX_PIXELS):
    """Load an animated tone texture (GIF, multi-frame TIFF/EXR) as ``(F, H, W, 4)``."""
    frames = read_frames(path, max_pixels=max_pixels)
    return np.stack([as_tone_texture(f, detail_at=detail_at) for f in frames])
