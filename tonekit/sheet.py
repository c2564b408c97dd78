"""Labelled contact sheets of tone textures, and of the TAM levels of the generators with one.

The generator sheet is the grid of every generator's tone texture, then one strip per
generator with a tonal art map (:func:`tonekit.generators.tam_names`): a heading
``"hatching TAM L0..L5 (tone levels, lightest first)"`` and :data:`SHEET_TAM_LEVELS`
square level thumbnails captioned ``L0`` ... ``L5``, drawn at the tiles' height.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from tonekit.generators import all_generators, make_tam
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


#: Tone levels of the TAM strips of :func:`generator_sheet`.
SHEET_TAM_LEVELS = 6


def _strip_shape(levels: int, thumb: int) -> tuple[int, int]:
    """``(height, width)`` of one TAM strip of ``levels`` square thumbnails of ``thumb`` px."""
    return _CAPTION + thumb + _CAPTION + _PAD, levels * (thumb + _PAD) + _PAD


def sheet_bytes(n: int, *, shape: tuple[int, int], columns: int = 4, tams: int = 0) -> int:
    """Bytes :func:`generator_sheet` holds at its peak for ``n`` textures of ``shape`` (H, W).

    The ``n`` RGBA float32 textures and the ``tams`` TAMs of :data:`SHEET_TAM_LEVELS`
    levels of ``H x H``, then the float32 canvas and its 8-bit copy (working copies of
    one tile at a time are in the budget's headroom).

    >>> sheet_bytes(1, shape=(10, 10)) > 10 * 10 * 4 * 4
    True
    >>> sheet_bytes(1, shape=(10, 10), tams=1) > sheet_bytes(1, shape=(10, 10))
    True
    """
    h, w = shape
    height, width = _sheet_shape(n, (w, h), columns, _TITLE)
    if tams:
        strip_h, strip_w = _strip_shape(SHEET_TAM_LEVELS, h)
        height, width = height + tams * strip_h, max(width, strip_w)
    textures = n * h * w + tams * SHEET_TAM_LEVELS * h * h
    return textures * 4 * 4 + height * width * 3 * (4 + 1)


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


def tam_strip(label: str, tam: np.ndarray, *, thumb: int, width: int | None = None) -> np.ndarray:
    """One row of TAM level thumbnails under a heading, ``(h, w, 3)`` float32 sRGB.

    The heading is ``"{label} L0..L{L-1} (tone levels, lightest first)"``; each
    level is shown ``thumb x thumb`` (area-averaged or nearest, over a checkerboard
    where transparent), framed by a 1-pixel grey line just outside it, and captioned
    ``L0``, ``L1``, ... The strip is white and
    ``width`` wide (at least its own width), thumbnails from the left.
    """
    tam = np.asarray(tam, np.float32)
    n = len(tam)
    height, own = _strip_shape(n, thumb)
    canvas = np.ones((height, max(own, width or 0), 3), np.float32)
    y0 = _CAPTION
    for k, level in enumerate(tam):
        x0 = _PAD + k * (thumb + _PAD)
        shown = over_checkerboard(level)
        interp = cv2.INTER_AREA if max(shown.shape[:2]) > thumb else cv2.INTER_NEAREST
        canvas[y0 : y0 + thumb, x0 : x0 + thumb] = cv2.resize(
            shown, (thumb, thumb), interpolation=interp
        )
    out = to_uint(canvas, 8)
    _label(out, f"{label} L0..L{n - 1} (tone levels, lightest first)", (_PAD, _CAPTION - 7))
    for k in range(n):
        # A thin frame just outside each thumbnail, so the bare-paper L0 shows as a tile.
        x0 = _PAD + k * (thumb + _PAD)
        cv2.rectangle(out, (x0 - 1, y0 - 1), (x0 + thumb, y0 + thumb), (190, 190, 190), 1)
        _label(out, f"L{k}", (_PAD + k * (thumb + _PAD), y0 + thumb + 15))
    return out.astype(np.float32) / 255.0


def _stack_rows(parts: Sequence[np.ndarray]) -> np.ndarray:
    """Stack ``(h, w_i, 3)`` images top to bottom, padding each with white to the widest."""
    width = max(p.shape[1] for p in parts)
    padded = [
        np.pad(p, ((0, 0), (0, width - p.shape[1]), (0, 0)), constant_values=1.0) for p in parts
    ]
    return np.concatenate(padded, axis=0)


_TITLE = "tonekit generators - x: tone (unlit -> lit), y: detail (full -> coarse)"


def generator_sheet(
    *, shape: tuple[int, int] = (128, 256), seed: int = 0, columns: int = 4, quiet: bool = True
) -> np.ndarray:
    """Contact sheet of every registered generator at its defaults (frame 0 if animated).

    Below the grid, one strip per generator with a TAM: its :data:`SHEET_TAM_LEVELS`
    levels at ``H x H`` (:func:`tam_strip`), at its TAM defaults and ``seed``.
    ``quiet=False`` draws a bar on stderr (one tick per generator) when stderr is a
    terminal; see :mod:`tonekit.progress`.
    """
    tiles, tams = [], []
    for gen in track(all_generators(), desc="sheet", quiet=quiet):
        tex = gen(shape, rng=seed)
        tiles.append((f"{gen.name} ({gen.category})", tex))
        if gen.tam is not None:
            side = max(shape[0], 16)  # TAMs are at least 8 a side; shown at the tiles' height
            tam = make_tam(gen.name, (side, side), levels=SHEET_TAM_LEVELS, rng=seed)
            tams.append((f"{gen.name} TAM", tam))
    grid = contact_sheet(
        tiles,
        columns=columns,
        tile_size=(shape[1], shape[0]),
        title=_TITLE,
    )
    if not tams:
        return grid
    return _stack_rows([grid, *(tam_strip(label, tam, thumb=shape[0]) for label, tam in tams)])
