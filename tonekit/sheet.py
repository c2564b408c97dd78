"""Labelled contact sheets of tone textures."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from generators import all_generators
from tonekit.io import to_uint
from tonekit.progress import track


def checkerboard(shape: tuple[int, int], *, cell: int = 8) -> np.ndarray:
    """Grey checkerboard ``(H, W, 3)`` used to show transparency."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w]
    light = ((yy // cell + xx // cell) % 2).astype(np.float32)
    return np.repeat((0.75 + 0.15 * light)[..., None], 3, axis=-1)


def over_checkerboard(texture: np.ndarray, *, cell: int = 8) -> np.ndarray:
    """Composite a straight-alpha RGBA texture over a checkerboard (in sRGB, for display)."""
    rgb, a = texture[..., :3], texture[..., 3:4]
    return rgb * a + checkerboard(texture.shape[:2], cell=cell) * (1.0 - a)


def _label(canvas: np.ndarray, text: str, org: tuple[int, int], scale: float = 0.42) -> None:
    # OpenCV draws text on 8-bit images only; the canvas is uint8 at this point.
    cv2.putText(canvas, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (25, 25, 25), 1, cv2.LINE_AA)


_PAD, _CAPTION, _HEAD = 10, 22, 34  # pixels around tiles, under them, above the grid


def _sheet_shape(n: int, tile_size: tuple[int, int], columns: int, title: str | None):
    """``(height, width)`` of the sheet for ``n`` tiles of ``tile_size`` (width, height)."""
    tw, th = tile_size
    columns = max(1, min(columns, n))
    rows = -(-n // columns)
    height = (_HEAD if title else 0) + rows * (th + _CAPTION + _PAD) + _PAD
    width = max(columns * (tw + _PAD) + _PAD, 11 * len(title or "") + 2 * _PAD)
    return height, width


def sheet_bytes(n: int, *, shape: tuple[int, int], columns: int = 4) -> int:
    """Bytes :func:`generator_sheet` holds at its peak for ``n`` textures of ``shape`` (H, W).

    The ``n`` RGBA float32 textures, then the float32 canvas and its 8-bit copy
    (working copies of one tile at a time are in the budget's headroom).

    >>> sheet_bytes(1, shape=(10, 10)) > 10 * 10 * 4 * 4
    True
    """
    h, w = shape
    height, width = _sheet_shape(n, (w, h), columns, _TITLE)
    return n * h * w * 4 * 4 + height * width * 3 * (4 + 1)


def contact_sheet(
    tiles: Sequence[tuple[str, np.ndarray]],
    *,
    columns: int = 4,
    tile_size: tuple[int, int] = (256, 128),
    title: str | None = None,
) -> np.ndarray:
    """Lay out ``(label, texture)`` pairs in a grid with a caption under each.

    Transparent parts show a checkerboard. Textures are resized to
    ``tile_size`` (width, height) with area averaging. Returns ``(H, W, 3)``
    float32 sRGB.
    """
    tw, th = tile_size
    pad, caption, head = _PAD, _CAPTION, _HEAD if title else 0
    columns = max(1, min(columns, len(tiles)))
    height, width = _sheet_shape(len(tiles), tile_size, columns, title)
    canvas = np.ones((height, width, 3), np.float32)
    for i, (_, tex) in enumerate(tiles):
        r, c = divmod(i, columns)
        y0 = head + pad + r * (th + caption + pad)
        x0 = pad + c * (tw + pad)
        shown = over_checkerboard(np.asarray(tex, np.float32))
        interp = cv2.INTER_AREA if shown.shape[1] > tw else cv2.INTER_NEAREST
        canvas[y0 : y0 + th, x0 : x0 + tw] = cv2.resize(shown, (tw, th), interpolation=interp)
    out = to_uint(canvas, 8)
    if title:
        _label(out, title, (pad, 24), scale=0.6)
    for i, (label, _) in enumerate(tiles):
        r, c = divmod(i, columns)
        y0 = head + pad + r * (th + caption + pad)
        _label(out, label, (pad + c * (tw + pad), y0 + th + 15))
    return out.astype(np.float32) / 255.0


_TITLE = "tonekit generators - x: tone (unlit -> lit), y: detail (full -> coarse)"


def generator_sheet(
    *, shape: tuple[int, int] = (128, 256), seed: int = 0, columns: int = 4, quiet: bool = True
) -> np.ndarray:
    """Contact sheet of every registered generator at its defaults (frame 0 if animated).

    ``quiet=False`` draws a bar on stderr (one tick per generator) when stderr is a
    terminal; see :mod:`tonekit.progress`.
    """
    tiles = []
    for gen in track(all_generators(), desc="sheet", quiet=quiet):
        tex = gen(shape, rng=seed)
        tiles.append((f"{gen.name} ({gen.category})", tex))
    return contact_sheet(
        tiles,
        columns=columns,
        tile_size=(shape[1], shape[0]),
        title=_TITLE,
    )
