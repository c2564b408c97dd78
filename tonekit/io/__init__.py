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

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
