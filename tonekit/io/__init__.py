"""Image I/O through OpenImageIO: images, sequences, named-channel EXRs, tone textures.

All writes are atomic (temporary file, then rename). Errors are
:class:`tonekit.errors.ImageIOError` naming the parameter and the value.
"""

from ._atomic import STALE_AFTER_S, atomic_path, clean_stale_temps, install_signal_cleanup
from ._convert import to_uint
from .images import (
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
from .tone_texture import as_tone_texture, load_tone_sequence, load_tone_texture

__all__ = [
    "DEFAULT_MAX_PIXELS",
    "STALE_AFTER_S",
    "READ_EXTENSIONS",
    "WRITE_FORMATS",
    "as_tone_texture",
    "atomic_path",
    "clean_stale_temps",
    "install_signal_cleanup",
    "load_tone_sequence",
    "load_tone_texture",
    "read_channels",
    "read_frames",
    "read_image",
    "read_layers",
    "to_uint",
    "write_channels",
    "write_frames",
    "write_image",
]
