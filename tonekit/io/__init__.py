"""Image I/O through OpenImageIO: images, sequences, named-channel EXRs, tone textures, TAMs.

All writes are atomic (a hidden temporary ``.NAME.tonekit-PID-XXXXXXXX.tmp.EXT``
beside the target, then a rename); the same input gives the same bytes (no
timestamps). Programs call :func:`install_signal_cleanup` once so that SIGTERM and
SIGHUP remove the temporaries of writes in progress; temporaries left by a killed
process are removed by the next write into their folder (see :mod:`._atomic`).
Reads check the pixel count from the header (``max_pixels``, default
:data:`DEFAULT_MAX_PIXELS`) before decoding, and keep C libraries' own messages off
stderr. Errors are :class:`tonekit.errors.ImageIOError` naming the parameter and
the value.
"""

from ._atomic import STALE_AFTER_S, atomic_path, clean_stale_temps, install_signal_cleanup
from ._convert import to_uint
from .images import (
    DEFAULT_JPEG_QUALITY,
    DEFAULT_MAX_PIXELS,
    READ_EXTENSIONS,
    WRITE_FORMATS,
    read_channels,
    read_frames,
    read_image,
    write_channels,
    write_frames,
    write_image,
)
from .layers import read_layers
from .png import encode_png, png_bytes
from .tam import TAM_EXTENSIONS, load_art_maps, load_tam, write_art_maps, write_tam
from .tone_texture import as_tone_texture, load_tone_sequence, load_tone_texture

__all__ = [
    "DEFAULT_JPEG_QUALITY",
    "DEFAULT_MAX_PIXELS",
    "STALE_AFTER_S",
    "READ_EXTENSIONS",
    "TAM_EXTENSIONS",
    "WRITE_FORMATS",
    "as_tone_texture",
    "atomic_path",
    "clean_stale_temps",
    "encode_png",
    "install_signal_cleanup",
    "load_art_maps",
    "load_tone_sequence",
    "load_tam",
    "load_tone_texture",
    "png_bytes",
    "read_channels",
    "read_frames",
    "read_image",
    "read_layers",
    "to_uint",
    "write_art_maps",
    "write_channels",
    "write_frames",
    "write_image",
    "write_tam",
]
