"""Image and image-sequence files through OpenImageIO.

Dtype contract: every function here returns ``(H, W, C)`` (or
``(F, H, W, C)``) float32 and accepts float arrays in [0, 1]. Integer pixels
exist only inside files, converted with rounding and clipping.

Colour encoding is explicit. Integer formats (PNG, 8/16-bit TIFF, WebP, GIF,
JPEG) store sRGB-encoded colour; float formats (EXR, float TIFF) store linear
colour. ``colorspace`` says what the *array* holds (default ``"srgb"``, the
toolkit convention) and the conversion to or from the file's encoding is done
here. Alpha and single AOV channels are never converted. ``"native"`` on read
returns the values exactly as stored.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
import threading
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from tonekit.errors import ImageIOError

from ._atomic import atomic_path
from ._convert import check_image_array, convert_colour, to_uint
from .formats import DEFAULT_JPEG_QUALITY, DEFAULT_MAX_PIXELS, READ_EXTENSIONS, WRITE_FORMATS

#: Formats another library handles, each in its own module imported on first use, so an
#: image read or write does not load Pillow or ffmpeg: GIF writing (Pillow keeps alpha,
#: OpenImageIO's GIF writer drops it) and MP4 (imageio-ffmpeg).
_FORMAT_MODULES = {".gif": "tonekit.io.gif", ".mp4": "tonekit.io.video"}


def _format_module(ext: str):
    return importlib.import_module(_FORMAT_MODULES[ext])


_JPEG = (".jpg", ".jpeg")
_OIIO_TYPE = {8: "uint8", 16: "uint16", "half": "half", "float": "float"}
_LINEAR_NAMES = ("linear", "lin_", "scene_linear", "acescg", "aces2065")


def _ext(path: Path, allowed, what: str) -> str:
    ext = path.suffix.lower()
    if ext not in allowed:
        raise ImageIOError(
            f"path: unsupported extension '{path.suffix or '(none)'}' for {what} '{path}'; "
            f"expected one of {', '.join(allowed)}"
        )
    return ext


def _is_linear(spec: oiio.ImageSpec) -> bool:
    """Whether a file stores linear colour: its colour-space tag, else its pixel type."""
    tag = _text(lambda: spec.get_string_attribute("oiio:ColorSpace")).lower()
    if tag:
        if any(tag.startswith(n) or n in tag for n in _LINEAR_NAMES):
            return True
        if "srgb" in tag or "rec709" in tag or "gamma" in tag:
            return False
    return spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)


def _text(get, fallback: str = "") -> str:
    """A string from OpenImageIO that may hold a file's raw, non-UTF-8 bytes."""
    try:
        return get()
    except UnicodeDecodeError:  # the binding decodes as UTF-8; corrupt files are not
        return fallback


def _oiio_error(inp=None) -> str:
    undecodable = "(the error message holds bytes that are not text)"
    msg = _text(inp.geterror, undecodable) if inp is not None else ""
    msg = msg or _text(oiio.geterror, undecodable)
    _text(oiio.geterror)  # clear OIIO's global error so it cannot leak into the next call
    return " ".join(msg.split()) or "unknown OpenImageIO error"


_quiet_lock = threading.Lock()
_quiet_state = {"depth": 0, "saved": None}


@contextlib.contextmanager
def quiet_stderr():
    """Silence file descriptor 2 (C libraries' own messages) for the duration of the block.

    libpng prints ``libpng error: ...`` lines to the process's stderr before
    OpenImageIO reports the same problem, which tonekit turns into its own one-line
    error; I found no OpenImageIO attribute that stops libpng doing so. Python's
    ``sys.stderr`` is flushed first so nothing of ours is lost. Re-entrant and
    thread-safe (reference-counted: fd 2 comes back when the last block ends); the
    redirect is process-wide, so other threads' stderr output meanwhile is dropped.
    """
    with _quiet_lock:
        if _quiet_state["depth"] == 0:
            try:
                sys.stderr.flush()
                saved = os.dup(2)
            except (OSError, AttributeError, ValueError):
                saved = None  # no usable fd 2 (embedded interpreters): nothing to silence
            if saved is not None:
                sink = os.open(os.devnull, os.O_WRONLY)
                os.dup2(sink, 2)
                os.close(sink)
            _quiet_state["saved"] = saved
        _quiet_state["depth"] += 1
    try:
        yield
    finally:
        with _quiet_lock:
            _quiet_state["depth"] -= 1
            saved = _quiet_state["saved"]
            if _quiet_state["depth"] == 0 and saved is not None:
                os.dup2(saved, 2)
                os.close(saved)
                _quiet_state["saved"] = None


def _open(path, *, max_pixels: int, what: str = "image"):
    path = Path(path)
    _ext(path, READ_EXTENSIONS, what)
    if not path.exists():
        raise ImageIOError(f"path: file not found: '{path}'")
    if not path.is_file():
        raise ImageIOError(f"path: not a file: '{path}'")
    if not os.access(path, os.R_OK):
        raise ImageIOError(f"path: permission denied: '{path}'")
    if path.stat().st_size == 0:
        raise ImageIOError(f"path: file is empty (0 bytes): '{path}'")
    # Keep straight alpha as stored: OpenImageIO premultiplies PNG/TIFF colour on read otherwise.
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    with quiet_stderr():
        inp = oiio.ImageInput.open(str(path), config)
    if inp is None:
        raise ImageIOError(f"path: cannot read '{path}': {_oiio_error()}")
    spec = inp.spec()
    try:
        if spec.width <= 0 or spec.height <= 0 or spec.nchannels <= 0:
            raise ImageIOError(f"path: image has zero size ({spec.width}x{spec.height}): '{path}'")
        # From the header, before any pixel is decoded.
        _check_pixels(spec.width * spec.height, max_pixels, path, f"{spec.width}x{spec.height}")
    except ImageIOError:
        inp.close()
        raise
    return path, inp


def _check_pixels(n: int, max_pixels: int, path: Path, what: str) -> None:
    if n > max_pixels:
        raise ImageIOError(
            f"path: '{path}' is {what} ({n / 2**20:.1f} Mpx), over the pixel limit of "
            f"{max_pixels / 2**20:.1f} Mpx (max_pixels={max_pixels})"
        )


def _read_current(inp, path: Path, subimage: int, colorspace: str) -> np.ndarray:
    spec = inp.spec()
    with quiet_stderr():
        data = inp.read_image(subimage, 0, 0, spec.nchannels, "float")
    if data is None:
        raise ImageIOError(f"path: '{path}' is corrupt or truncated: {_oiio_error(inp)}")
    data = np.asarray(data, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    if not np.all(np.isfinite(data)):
        raise ImageIOError(f"path: '{path}' contains NaN or infinite pixel values")
    if colorspace != "native":
        data = convert_colour(data, src="linear" if _is_linear(spec) else "srgb", dst=colorspace)
    return np.ascontiguousarray(data)


def _check_colorspace(colorspace: str, *, native_ok: bool) -> None:
    allowed = ("srgb", "linear", "native") if native_ok else ("srgb", "linear")
    if colorspace not in allowed:
        raise ImageIOError(
            f"colorspace: expected one of {', '.join(map(repr, allowed))}, got {colorspace!r}"
        )


def read_image(
    path, *, colorspace: str = "srgb", max_pixels: int = DEFAULT_MAX_PIXELS
) -> np.ndarray:
    """Read the first image of a file as ``(H, W, C)`` float32.

    Parameters
    ----------
    path : str or Path
        A PNG, TIFF, EXR, WebP, GIF or JPEG file.
    colorspace : {'srgb', 'linear', 'native'}
        Encoding of the returned colour channels; 'native' returns stored values.
    max_pixels : int
        Refuse images larger than this (default 64 Mpx).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.png")
    >>> write_image(p, np.full((2, 3, 3), 0.5, np.float32))
    >>> read_image(p).shape
    (2, 3, 3)
    """
    _check_colorspace(colorspace, native_ok=True)
    path, inp = _open(path, max_pixels=max_pixels)
    try:
        return _read_current(inp, path, 0, colorspace)
    finally:
        inp.close()


def each_subimage(
    inp, path: Path, *, max_pixels: int, describe, unit: str = "subimage", cumulative=True
):
    """Yield ``(index, spec)`` of every subimage of an open file, in order.

    The pixels of all subimages so far (of each one alone, with ``cumulative=False``)
    are checked against ``max_pixels`` before it is decoded (``describe(index, spec,
    total)`` words the size for the error). When the
    file stops early (a truncated or corrupt file: fewer subimages than it declares, or
    a read error instead of the end) an :class:`ImageIOError` names the ``unit`` it
    stopped after. One loop for every multi-image reader (frames, TAM levels, passes).
    """
    declared = inp.spec().get_int_attribute("oiio:subimages", 0)
    total = 0
    index = 0
    while True:
        with quiet_stderr():
            if not inp.seek_subimage(index, 0):
                break
        spec = inp.spec()
        total = (total if cumulative else 0) + spec.width * spec.height
        _check_pixels(total, max_pixels, path, describe(index, spec, total))
        yield index, spec
        index += 1
    # The loop ends when seeking fails: at the end of the file, or where a truncated
    # or corrupt file stops (GIF readers then report an I/O error, not an end).
    end_error = _oiio_error(inp) if inp.has_error else ""
    if end_error.lower().startswith(f"could not seek to subimage {index}"):
        end_error = ""  # TIFF's way of saying "no more subimages"
    if end_error or (declared and index < declared):
        raise ImageIOError(
            f"path: '{path}' is truncated or corrupt after {unit} {index} "
            f"({end_error or f'{declared} {unit}s declared'})"
        )


def read_frames(
    path, *, colorspace: str = "srgb", max_pixels: int = DEFAULT_MAX_PIXELS
) -> np.ndarray:
    """Read every frame (subimage) of a GIF, TIFF or EXR as ``(F, H, W, C)`` float32.

    MP4 files are read through imageio-ffmpeg. A single-image file gives F = 1.
    """
    _check_colorspace(colorspace, native_ok=True)
    if Path(path).suffix.lower() == ".mp4":
        return _format_module(".mp4").read_mp4(path, max_pixels=max_pixels)
    path, inp = _open(path, max_pixels=max_pixels, what="image sequence")
    frames = []
    try:
        first = inp.spec()
        shape = (first.width, first.height, first.nchannels)
        for index, spec in each_subimage(
            inp,
            path,
            max_pixels=max_pixels,
            describe=lambda i, sp, _: f"{i + 1} frames of {sp.width}x{sp.height}",
            unit="frame",
        ):
            if (spec.width, spec.height, spec.nchannels) != shape:
                raise ImageIOError(f"path: frames of '{path}' differ in size or channels")
            frames.append(_read_current(inp, path, index, colorspace))
    finally:
        with quiet_stderr():
            inp.close()
        _text(oiio.geterror)  # never leave a pending global error (OIIO prints it at exit)
    return np.stack(frames)


def _depth(ext: str, bit_depth) -> object:
    fmt = WRITE_FORMATS[ext]
    if bit_depth is None:
        return fmt.default
    if bit_depth == 32:
        bit_depth = "float"
    if bit_depth not in fmt.depths:
        raise ImageIOError(
            f"bit_depth: {ext} files take {', '.join(map(str, fmt.depths))}, got {bit_depth!r}"
        )
    return bit_depth


def _encode(frame: np.ndarray, depth, colorspace: str) -> np.ndarray:
    file_space = "linear" if depth in ("half", "float") else "srgb"
    data = convert_colour(frame, src=colorspace, dst=file_space)
    if depth in (8, 16):
        return to_uint(data, depth)
    return np.ascontiguousarray(data, dtype=np.float32)


def _spec(
    frame: np.ndarray, depth, channel_names=None, fps=None, ext_is_webp: bool = False
) -> oiio.ImageSpec:
    h, w, c = frame.shape
    spec = oiio.ImageSpec(w, h, c, _OIIO_TYPE[depth])
    # OpenImageIO stamps EXR, TIFF and JPEG (Exif) files with the current time unless
    # DateTime is set; an empty value writes none, so the same pixels give the same bytes.
    spec.attribute("DateTime", "")
    if channel_names is not None:
        spec.channelnames = tuple(channel_names)
    if c in (2, 4) and channel_names is None:
        spec.alpha_channel = c - 1
    spec.attribute(
        "oiio:ColorSpace", "lin_rec709_scene" if depth in ("half", "float") else "srgb_rec709_scene"
    )
    if fps is not None:
        spec.attribute("FramesPerSecond", oiio.TypeDesc("rational"), (int(round(fps * 1000)), 1000))
    if ext_is_webp:
        spec.attribute("compression", "lossless")  # tone textures must survive a round trip
    if depth in (8, 16) and channel_names is None:
        spec.attribute("oiio:UnassociatedAlpha", 1)  # straight alpha: do not premultiply
    return spec


def _write_subimages(path: Path, frames: list[np.ndarray], specs: list[oiio.ImageSpec]) -> None:
    """Write ``frames`` (already encoded) as the subimages of one file, atomically."""
    with atomic_path(path) as tmp:
        out = oiio.ImageOutput.create(str(tmp))
        if out is None:
            raise ImageIOError(f"path: cannot create '{path}': {_oiio_error()}")
        try:
            if not out.open(str(tmp), specs if len(specs) > 1 else specs[0]):
                raise ImageIOError(f"path: cannot write '{path}': {_oiio_error(out)}")
            for i, (frame, spec) in enumerate(zip(frames, specs, strict=True)):
                if i and not out.open(str(tmp), spec, "AppendSubimage"):
                    raise ImageIOError(
                        f"path: cannot append frame {i} to '{path}': {_oiio_error(out)}"
                    )
                if not out.write_image(frame):
                    raise ImageIOError(f"path: writing '{path}' failed: {_oiio_error(out)}")
        finally:
            out.close()


def _check_quality(quality, ext: str) -> int | None:
    if quality is None:
        return DEFAULT_JPEG_QUALITY if ext in _JPEG else None
    if ext not in _JPEG:
        raise ImageIOError(f"quality: applies to .jpg/.jpeg files only, got it for '{ext}'")
    if isinstance(quality, bool) or not isinstance(quality, int | np.integer):
        raise ImageIOError(f"quality: expected an integer in [1, 100], got {quality!r}")
    if not 1 <= quality <= 100:
        raise ImageIOError(f"quality: expected an integer in [1, 100], got {quality}")
    return int(quality)


def _opaque_for_jpeg(frame: np.ndarray, path: Path) -> np.ndarray:
    """Drop an alpha that is opaque everywhere; refuse any other (JPEG has no alpha)."""
    c = frame.shape[-1]
    if c not in (1, 2, 3, 4):
        raise ImageIOError(f"image: JPEG holds grey or RGB, got {c} channels for '{path}'")
    if c in (2, 4):
        alpha = frame[..., -1]
        # Opaque as stored: alpha rounds to 255 in 8 bits.
        if float(alpha.min()) < 1.0 - 0.5 / 255.0:
            raise ImageIOError(
                f"image: JPEG has no alpha channel and this image is not opaque (minimum "
                f"alpha {float(alpha.min()):.3g}) for '{path}'; write .png, .webp or .tif to "
                "keep the transparency, or render over an opaque background"
            )
        frame = frame[..., :-1]
    return np.ascontiguousarray(frame)


def write_image(
    path, image, *, bit_depth=None, colorspace: str = "srgb", quality: int | None = None
) -> None:
    """Write one image atomically; the format comes from the extension.

    Parameters
    ----------
    path : str or Path
        ``.png`` (8 or 16 bit), ``.tif`` (8, 16, 'half', 'float'), ``.exr``
        ('half' or 'float'), ``.webp``, ``.gif`` or ``.jpg``/``.jpeg`` (8 bit).
    image : (H, W) or (H, W, C) float array in [0, 1]
        C = 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA (straight alpha). JPEG has no alpha:
        an alpha channel that is opaque everywhere is dropped, any other is refused
        with :class:`ImageIOError` (tonekit does not guess a background to composite on).
    bit_depth : int or str, optional
        Storage depth; the format's default when omitted (PNG 8, TIFF 16, EXR half).
    colorspace : {'srgb', 'linear'}
        Encoding of ``image``'s colour; converted to the file's encoding.
    quality : int in [1, 100], optional
        JPEG quality (default :data:`DEFAULT_JPEG_QUALITY`, 95); JPEG files only.

    Files are reproducible: the same array gives the same bytes on every run (no
    timestamp is embedded).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.jpg")
    >>> write_image(p, np.full((8, 8, 3), 0.5, np.float32), quality=90)
    >>> read_image(p).shape
    (8, 8, 3)
    """
    _check_colorspace(colorspace, native_ok=False)
    path = Path(path)
    ext = _ext(path, WRITE_FORMATS, "image")
    depth = _depth(ext, bit_depth)
    quality = _check_quality(quality, ext)
    frame = check_image_array(image)
    if ext in _JPEG:
        frame = _opaque_for_jpeg(frame, path)
        spec = _spec(frame, depth)
        spec.attribute("Compression", f"jpeg:{quality}")
        _write_subimages(path, [_encode(frame, depth, colorspace)], [spec])
        return
    if ext == ".gif":
        _format_module(".gif").write_gif(path, frame[None], fps=12.0, colorspace=colorspace)
        return
    spec = _spec(frame, depth, ext_is_webp=ext == ".webp")
    _write_subimages(path, [_encode(frame, depth, colorspace)], [spec])


def write_frames(
    path, frames, *, fps: float = 12.0, bit_depth=None, colorspace: str = "srgb"
) -> None:
    """Write an ``(F, H, W, C)`` sequence: animated GIF, multi-frame TIFF/EXR, or MP4.

    GIF keeps a 1-bit alpha (written with Pillow, see :mod:`tonekit.io.gif`) and, as
    GIF encoders do, stores identical consecutive frames once with a longer
    duration (playback is unchanged; use TIFF/EXR to keep every frame); MP4 (through
    imageio-ffmpeg, H.264) drops alpha by compositing over white.
    """
    _check_colorspace(colorspace, native_ok=False)
    path = Path(path)
    if not (isinstance(fps, int | float) and np.isfinite(fps) and 0 < fps <= 240):
        raise ImageIOError(f"fps: expected a number in (0, 240], got {fps!r}")
    arr = np.asarray(frames)
    if arr.ndim == 3:
        arr = arr[..., None]
    if arr.ndim != 4 or arr.shape[0] == 0:
        raise ImageIOError(
            f"frames: expected an (F, H, W[, C]) array with F >= 1, got shape {arr.shape}"
        )
    if path.suffix.lower() == ".mp4":
        _format_module(".mp4").write_mp4(
            path,
            np.stack([check_image_array(f, "frames") for f in arr]),
            fps=fps,
            colorspace=colorspace,
        )
        return
    ext = path.suffix.lower()
    if ext == ".gif":
        _format_module(".gif").write_gif(
            path,
            np.stack([check_image_array(f, "frames") for f in arr]),
            fps=fps,
            colorspace=colorspace,
        )
        return
    if ext not in WRITE_FORMATS or not WRITE_FORMATS[ext].multi:
        multi = [e for e, f in WRITE_FORMATS.items() if f.multi] + [".mp4"]
        raise ImageIOError(
            f"path: '{path}' cannot hold an image sequence; expected one of {', '.join(multi)}"
        )
    depth = _depth(ext, bit_depth)
    checked = [check_image_array(f, "frames") for f in arr]
    _write_subimages(
        path,
        [_encode(f, depth, colorspace) for f in checked],
        [_spec(f, depth, fps=fps) for f in checked],
    )


def write_channels(path, channels: dict, *, bit_depth="float", attributes=None) -> None:
    """Write named single channels (AOVs) into one EXR, values stored unchanged.

    ``channels`` maps a name (``'x'``, ``'normal.X'``...) to an ``(H, W)``
    array; every array must have the same shape. ``attributes`` are written into the
    header: a (4, 4) array as an OpenEXR ``M44f`` (``worldToCamera``, ``worldToNDC``),
    a 1-D array of up to 16 numbers as floats, a float, int or string as itself.
    """
    path = Path(path)
    if path.suffix.lower() != ".exr":
        raise ImageIOError(f"path: named channels need an .exr file, got '{path}'")
    depth = _depth(".exr", bit_depth)
    if not channels:
        raise ImageIOError("channels: expected at least one channel")
    planes = []
    for name, plane in channels.items():
        arr = np.asarray(plane, dtype=np.float32)
        if arr.ndim != 2:
            raise ImageIOError(
                f"channels[{name!r}]: expected an (H, W) array, got shape {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise ImageIOError(f"channels[{name!r}]: contains NaN or infinite values")
        planes.append(arr)
    if len({p.shape for p in planes}) != 1:
        shapes = {n: p.shape for n, p in zip(channels, planes, strict=True)}
        raise ImageIOError(f"channels: every channel must have the same shape, got {shapes}")
    data = np.ascontiguousarray(np.stack(planes, axis=-1))
    spec = _spec(data, depth, channel_names=list(channels))
    for name, value in (attributes or {}).items():
        _set_attribute(spec, name, value)
    _write_subimages(path, [data], [spec])


def _set_attribute(spec: oiio.ImageSpec, name: str, value) -> None:
    arr = np.asarray(value)
    if arr.shape == (4, 4):
        spec.attribute(name, oiio.TypeDesc("matrix"), tuple(float(v) for v in arr.reshape(-1)))
    elif arr.ndim == 1 and 1 < arr.size <= 16 and arr.dtype.kind in "fi":
        spec.attribute(name, oiio.TypeDesc(f"float[{arr.size}]"), tuple(map(float, arr)))
    elif isinstance(value, str | int | float) and not isinstance(value, bool):
        spec.attribute(name, value)
    else:
        raise ImageIOError(
            f"attributes[{name!r}]: expected a 4x4 matrix, up to 16 numbers, a number or a "
            f"string, got {value!r}"
        )


def read_channels(path, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> dict[str, np.ndarray]:
    """Read every channel of an image file into ``{name: (H, W) float32}``, values as stored."""
    path, inp = _open(path, max_pixels=max_pixels)
    try:
        names = _text(lambda: list(inp.spec().channelnames), None)
        if names is None:
            raise ImageIOError(f"path: '{path}' has channel names that are not text")
        data = _read_current(inp, path, 0, "native")
    finally:
        inp.close()
    return {name: np.ascontiguousarray(data[..., i]) for i, name in enumerate(names)}
