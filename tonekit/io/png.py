"""PNG bytes in memory, fast: the studio's previews and renders.

PIL's PNG encoder always runs libpng-style adaptive row filtering (five filters tried
on every row), which costs as much as the compression itself; for a preview sent over
loopback, unfiltered rows and zlib level 1 are twice as fast at about the same size
(a 474 x 552 render: 5 ms and 120 KiB against PIL's 10 ms and 114 KiB at
``compress_level=1``). The file is a plain PNG (IHDR, one IDAT, IEND): every decoder
reads the same pixels as from PIL's file.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from ._convert import to_uint

#: PNG colour type of 1, 2, 3 and 4 channels: grey, grey + alpha, RGB, RGBA.
_COLOUR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}
_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(pixels: np.ndarray, *, level: int = 1) -> bytes:
    """An 8-bit PNG of ``pixels``, (H, W) or (H, W, C) uint8 with C in 1..4 (G, GA, RGB, RGBA).

    Rows unfiltered, one IDAT compressed by zlib at ``level`` (0-9). Same pixels, same bytes.

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> from PIL import Image
    >>> px = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4)
    >>> data = encode_png(px)
    >>> np.array_equal(np.asarray(Image.open(io.BytesIO(data))), px)
    True
    """
    px = np.asarray(pixels)
    if px.ndim == 2:
        px = px[..., None]
    if px.dtype != np.uint8 or px.ndim != 3 or px.shape[2] not in _COLOUR_TYPES:
        raise ValueError(f"pixels: expected (H, W) or (H, W, 1-4) uint8, got {px.dtype} {px.shape}")
    h, w, c = px.shape
    if h == 0 or w == 0:
        raise ValueError(f"pixels: expected at least one pixel, got shape {px.shape}")
    if isinstance(level, bool) or not isinstance(level, int) or not 0 <= level <= 9:
        raise ValueError(f"level: expected an integer in [0, 9], got {level!r}")
    rows = np.empty((h, 1 + w * c), np.uint8)
    rows[:, 0] = 0  # filter type None on every row
    rows[:, 1:] = px.reshape(h, w * c)
    header = struct.pack(">IIBBBBB", w, h, 8, _COLOUR_TYPES[c], 0, 0, 0)
    return (
        _SIGNATURE
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(rows.data, level))
        + _chunk(b"IEND", b"")
    )


def png_bytes(image: np.ndarray, *, level: int = 1) -> bytes:
    """An 8-bit PNG of a float ``(H, W, C)`` image in [0, 1] (rounded and clipped, as
    :func:`tonekit.io.to_uint`), by :func:`encode_png`."""
    return encode_png(to_uint(image, 8), level=level)
