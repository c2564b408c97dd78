"""The image formats tonekit reads and writes, and the limits of a read: plain data, so that
a command can name them (in its help, in a clash check) without loading OpenImageIO.

>>> WRITE_FORMATS[".exr"].multi, WRITE_FORMATS[".png"].depths
(True, (8, 16))
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "DEFAULT_JPEG_QUALITY",
    "DEFAULT_MAX_PIXELS",
    "READ_EXTENSIONS",
    "TAM_EXTENSIONS",
    "WRITE_FORMATS",
    "FileFormat",
]

#: Default pixel limit for reading (per frame times frames): 64 Mpx.
DEFAULT_MAX_PIXELS = 64 * 1024 * 1024


@dataclass(frozen=True)
class FileFormat:
    """What a file extension can hold."""

    depths: tuple  # allowed bit depths: 8, 16, "half", "float"
    default: object
    multi: bool  # can hold several frames (subimages)


WRITE_FORMATS = {
    ".png": FileFormat((8, 16), 8, False),
    ".tif": FileFormat((8, 16, "half", "float"), 16, True),
    ".tiff": FileFormat((8, 16, "half", "float"), 16, True),
    ".exr": FileFormat(("half", "float"), "half", True),
    ".webp": FileFormat((8,), 8, False),
    ".gif": FileFormat((8,), 8, True),
    ".jpg": FileFormat((8,), 8, False),
    ".jpeg": FileFormat((8,), 8, False),
}
READ_EXTENSIONS = tuple(WRITE_FORMATS)
#: JPEG quality used when ``write_image`` is not given one.
DEFAULT_JPEG_QUALITY = 95
#: Extensions a TAM or its art maps can be written to (one subimage a level).
TAM_EXTENSIONS = (".tif", ".tiff", ".exr")
