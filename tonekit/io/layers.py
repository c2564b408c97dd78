"""Every channel of a multi-layer file: multi-part EXRs (one part per pass, as Blender
writes them) as well as single-part ones, with the file's attributes.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from tonekit import io
>>> p = pathlib.Path(tempfile.mkdtemp()) / "a.exr"
>>> io.write_channels(p, {"depth": np.ones((2, 3), np.float32)})
>>> channels, attributes = read_layers(p)
>>> sorted(channels), channels["depth"].shape
(['depth'], (2, 3))
"""

from __future__ import annotations

import numpy as np

from tonekit.errors import ImageIOError

from .images import DEFAULT_MAX_PIXELS, _open, _read_current, _text, each_subimage

#: Attributes that describe the file's layout rather than its content: not returned.
_LAYOUT_ATTRIBUTES = ("oiio:", "openexr:", "compression", "name", "PixelAspectRatio")


def layer_shapes(path, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> list[tuple[int, int, int]]:
    """``(width, height, channels)`` of every part of ``path``, from the headers only (no
    pixel is decoded): what :func:`read_layers` would allocate, for a budget check first.
    """
    path, inp = _open(path, max_pixels=max_pixels)
    try:
        return [
            (spec.width, spec.height, spec.nchannels)
            for _, spec in each_subimage(
                inp,
                path,
                max_pixels=max_pixels,
                describe=lambda i, sp, _: f"part {i} of {sp.width}x{sp.height}",
                unit="part",
                cumulative=False,
            )
        ]
    finally:
        inp.close()


def read_layers(path, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> tuple[dict, dict]:
    """``({channel: (H, W) float32}, {attribute: value})`` of every part of ``path``.

    Channel names are as stored (``ViewLayer.Normal.X``); every part must have the same
    size. Attributes are the first part's (``worldToCamera``, ``worldToNDC``, ...).
    """
    path, inp = _open(path, max_pixels=max_pixels)
    channels: dict[str, np.ndarray] = {}
    try:
        first = inp.spec()
        size = (first.width, first.height)
        attributes = {
            a.name: a.value
            for a in first.extra_attribs
            if not a.name.startswith(_LAYOUT_ATTRIBUTES)
        }
        for subimage, spec in each_subimage(
            inp,
            path,
            max_pixels=max_pixels,
            describe=lambda i, sp, _: f"part {i} of {sp.width}x{sp.height}",
            unit="part",
            cumulative=False,  # each pass is an image of its own, as a renderer writes it
        ):
            if (spec.width, spec.height) != size:
                raise ImageIOError(
                    f"path: '{path}' part {subimage} is {spec.width}x{spec.height}, the first "
                    f"{size[0]}x{size[1]}: every pass must have the same size"
                )
            names = _text(lambda spec=spec: list(spec.channelnames), None)
            if names is None:
                raise ImageIOError(f"path: '{path}' has channel names that are not text")
            data = _read_current(inp, path, subimage, "native")
            for i, name in enumerate(names):
                if name in channels:
                    raise ImageIOError(f"path: '{path}' holds the channel {name!r} twice")
                channels[name] = np.ascontiguousarray(data[..., i])
    finally:
        inp.close()
    return channels, attributes
