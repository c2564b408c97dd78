# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from ._atomic import STALE_AFTER_S, atomic_path, clean_stale_temps, install_signal_cleanup
from ._convert import to_uint
from .formats import (
    DEFAULT_JPEG_QUALITY,
    DEFAULT_MAX_PIXELS,
    READ_EXTENSIONS,
    TAM_EXTENSIONS,
    WRITE_FORMATS,
)
from .images import (
    read_channels,
    read_frames,
    read_image,
    write_channels,
    write_frames,
    write_image,
)
from .layers import layer_shapes, read_layers
from .png import encode_png, png_bytes
from .tam import load_art_maps, load_tam, write_art_maps, write_tam
from .tone_texture import as_tone_texture, load_tone_sequence, load_tone_texture

__all__ = [
    "DEFAULT_JPEG_QUALITY",
    "DEFAULT_MAX_PIXELS",
    "READ_EXTENSIONS",
    "STALE_AFTER_S",
    "TAM_EXTENSIONS",
    "WRITE_FORMATS",
    "as_tone_texture",
    "atomic_path",
    "clean_stale_temps",
    "encode_png",
    "install_signal_cleanup",
    "layer_shapes",
    "load_art_maps",
    "load_tam",
    "load_tone_sequence",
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
