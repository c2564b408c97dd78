"""Tonal art maps (TAMs) and their drawn mip chains on disk.

A TAM is ``(L, H, W, 4)`` float32, one tone-texture-like RGBA image per tone
level, level 0 the lightest (DESIGN.md, 0.2; :mod:`tonekit.generators.tam`). On disk it
is a multi-subimage TIFF (8/16-bit sRGB, or half/float linear) or EXR
(multi-part, half/float linear): **one subimage a level, lightest first**.

Every subimage carries a marker in its ``ImageDescription`` (the one free-text
tag both TIFF and EXR keep through OpenImageIO)::

    tonekit:tam level=K levels=L

EXR parts also get typed attributes for other tools (``tonekit:tam = "levels"``,
``tonekit:levels = L``, ``tonekit:level = K``) and the part name ``levelK``.

:func:`load_tam` places marked subimages by their ``level``, so the order in
the file does not matter, and refuses a marked file whose levels are missing,
repeated or disagree on ``L``. A multi-subimage TIFF/EXR **without** the marker
(an animated tone texture, a TAM from another tool) loads as levels in file
order; a single image is refused (a TAM needs at least 2 levels).

The **art maps** of :func:`tonekit.generators.make_art_maps` (a list, one item per
drawn mip level ``m``, each ``(V, L, H >> m, W >> m, 4)``) are stored the same
way, one subimage per (mip, detail row, level), mip-major then row then
level, each marked::

    tonekit:art-maps mip=M row=V level=K mips=NM rows=NV levels=NL

(EXR parts are named ``mipM.rowV.levelK``). :func:`load_art_maps` rebuilds the
list and needs the marker.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from tonekit.errors import ImageIOError

from ._convert import check_image_array
from .formats import TAM_EXTENSIONS
from .images import (
    DEFAULT_MAX_PIXELS,
    _depth,
    _encode,
    _open,
    _read_current,
    _spec,
    _text,
    _write_subimages,
    each_subimage,
    quiet_stderr,
)
from .tone_texture import as_tone_texture

__all__ = ["TAM_EXTENSIONS", "load_art_maps", "load_tam", "write_art_maps", "write_tam"]

_TAM_TAG = "tonekit:tam"
_ART_TAG = "tonekit:art-maps"
_FIELD_RE = re.compile(r"([a-z]+)=(\d+)")


def _tam_path(path, what: str) -> tuple[Path, str]:
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in TAM_EXTENSIONS:
        raise ImageIOError(
            f"path: {what} is written as {', '.join(TAM_EXTENSIONS)} (one subimage a level), "
            f"got '{path.suffix or '(none)'}' for '{path}'"
        )
    return path, ext


def _check_levels_array(arr, name: str) -> np.ndarray:
    """An ``(L, H, W, 4)`` float array with L >= 2, as float32."""
    a = np.asarray(arr)
    if a.ndim != 4 or a.shape[-1] != 4:
        raise ImageIOError(
            f"{name}: expected an (L, H, W, 4) float array (one RGBA image a level), "
            f"got shape {a.shape}"
        )
    if a.shape[0] < 2:
        raise ImageIOError(f"{name}: a TAM needs at least 2 levels, got {a.shape[0]}")
    return np.stack([check_image_array(level, name) for level in a])


def _marked_spec(
    level: np.ndarray, depth, ext: str, description: str, part: str, attrs: dict, full=None
):
    spec = _spec(level, depth)
    spec.attribute("ImageDescription", description)
    if ext == ".exr":
        if full is not None:  # the parts of a multi-part EXR share one display window
            spec.full_width, spec.full_height = full
        spec.attribute("oiio:subimagename", part)
        for key, value in attrs.items():
            spec.attribute(key, value)
    return spec


def write_tam(path, tam, *, bit_depth=None) -> None:
    """Write a TAM ``(L, H, W, 4)`` as a multi-subimage TIFF or EXR, one subimage a level.

    Parameters
    ----------
    path : str or Path
        ``.tif``/``.tiff`` (8 or 16 bit sRGB, or 'half'/'float' linear; default 16)
        or ``.exr`` ('half' or 'float' linear; default 'half').
    tam : (L, H, W, 4) float array in [0, 1]
        sRGB colour, straight alpha, level 0 the lightest, L >= 2.
    bit_depth : int or str, optional
        Storage depth; the format's default when omitted.

    The write is atomic and reproducible (same array, same bytes). Each subimage
    is marked ``tonekit:tam level=K levels=L`` (see the module docstring).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "tam.tif")
    >>> tam = np.ones((3, 8, 8, 4), np.float32)
    >>> tam[1:, :2, :, :3] = 0.0
    >>> write_tam(p, tam, bit_depth=8)
    >>> load_tam(p).shape
    (3, 8, 8, 4)
    """
    path, ext = _tam_path(path, "a TAM")
    depth = _depth(ext, bit_depth)
    levels = _check_levels_array(tam, "tam")
    n = len(levels)
    specs = [
        _marked_spec(
            level,
            depth,
            ext,
            f"{_TAM_TAG} level={k} levels={n}",
            f"level{k}",
            {_TAM_TAG: "levels", "tonekit:levels": n, "tonekit:level": k},
        )
        for k, level in enumerate(levels)
    ]
    _write_subimages(path, [_encode(level, depth, "srgb") for level in levels], specs)


def write_art_maps(path, maps, *, bit_depth=None) -> None:
    """Write a TAM's drawn mip chain (:func:`tonekit.generators.make_art_maps`) into one TIFF
    or EXR.

    ``maps`` is a list, item ``m`` the mip level ``m`` of shape ``(V, L, h_m, w_m, 4)``:
    every item has the same ``V >= 1`` and ``L >= 2``, and ``h_m, w_m`` are
    ``h_0 >> m, w_0 >> m``. One subimage per (mip, row, level), marked (module
    docstring); ``bit_depth`` as for :func:`write_tam`.
    """
    path, ext = _tam_path(path, "art maps")
    depth = _depth(ext, bit_depth)
    if isinstance(maps, np.ndarray) or not isinstance(maps, list | tuple) or not maps:
        raise ImageIOError(
            "maps: expected a non-empty list of (V, L, h, w, 4) arrays, one a mip level, "
            f"got {type(maps).__name__}"
        )
    arrays = [np.asarray(m) for m in maps]
    first = arrays[0]
    if first.ndim != 5 or first.shape[-1] != 4:
        raise ImageIOError(f"maps[0]: expected a (V, L, h, w, 4) array, got shape {first.shape}")
    rows, n, h0, w0 = first.shape[:4]
    if rows < 1 or n < 2:
        raise ImageIOError(
            f"maps[0]: expected at least 1 detail row and 2 levels, got shape {first.shape}"
        )
    for m, arr in enumerate(arrays):
        want = (rows, n, max(1, h0 >> m), max(1, w0 >> m), 4)
        if arr.shape != want:
            raise ImageIOError(
                f"maps[{m}]: mip {m} of a {w0}x{h0} chain with {rows} row(s) and {n} levels "
                f"must have shape {want}, got {arr.shape}"
            )
    frames, specs = [], []
    for m, arr in enumerate(arrays):
        for v in range(rows):
            for k in range(n):
                level = check_image_array(arr[v, k], f"maps[{m}]")
                frames.append(_encode(level, depth, "srgb"))
                specs.append(
                    _marked_spec(
                        level,
                        depth,
                        ext,
                        f"{_ART_TAG} mip={m} row={v} level={k} "
                        f"mips={len(arrays)} rows={rows} levels={n}",
                        f"mip{m}.row{v}.level{k}",
                        {_TAM_TAG: "art-maps"},
                        full=(w0, h0),
                    )
                )
    _write_subimages(path, frames, specs)


def _marker(spec) -> tuple[str | None, dict[str, int]]:
    """The tonekit tag of a subimage (``'tonekit:tam'``, ``'tonekit:art-maps'``) and its fields."""
    text = _text(lambda: spec.get_string_attribute("ImageDescription"))
    head, _, rest = text.strip().partition(" ")
    if head not in (_TAM_TAG, _ART_TAG):
        return None, {}
    return head, {k: int(v) for k, v in _FIELD_RE.findall(rest)}


def _read_subimages(path, *, max_pixels: int, what: str):
    """Every subimage as ``[(tag, fields, (h, w, C) float32 sRGB)]``; sizes may differ."""
    path, inp = _open(path, max_pixels=max_pixels, what=what)
    out = []
    try:
        for index, spec in each_subimage(
            inp,
            path,
            max_pixels=max_pixels,
            describe=lambda i, _, total: f"{i + 1} subimages, {total} pixels in all",
        ):
            tag, fields = _marker(spec)
            out.append((tag, fields, _read_current(inp, path, index, "srgb")))
    finally:
        with quiet_stderr():
            inp.close()
        _text(oiio.geterror)  # never leave a pending global error
    return path, out


def load_tam(path, *, detail_at: str = "top", max_pixels: int = DEFAULT_MAX_PIXELS) -> np.ndarray:
    """Load a TAM written by :func:`write_tam` (or any multi-subimage TIFF/EXR) as ``(L, H, W, 4)``.

    Parameters
    ----------
    path : str or Path
        A ``.tif``, ``.tiff`` or ``.exr`` file with one subimage a level. Marked
        subimages (``tonekit:tam level=K levels=L``) are placed by their level; a file
        without the marker gives its subimages as levels in file order; a file of
        one image is refused (a TAM needs at least 2 levels); an art-map file is
        refused (read it with :func:`load_art_maps`).
    detail_at : {'top', 'bottom'}
        As for :func:`~tonekit.io.load_tone_texture`, applied to every level: a
        TAM level has no detail axis, so 'bottom' only flips each level's rows
        back (for files written with ``tonekit texture --detail-at bottom``).
    max_pixels : int
        Refuse files whose subimages hold more pixels than this in all.

    Returns
    -------
    ndarray, (L, H, W, 4) float32
        sRGB colour, straight alpha, level 0 first. Grey becomes RGB and a missing
        alpha becomes opaque, as for tone textures.
    """
    if detail_at not in ("top", "bottom"):
        raise ImageIOError(f"detail_at: expected 'top' or 'bottom', got {detail_at!r}")
    path, _ = _tam_path(path, "a TAM")
    path, subs = _read_subimages(path, max_pixels=max_pixels, what="TAM")
    tags = {tag for tag, _, _ in subs}
    if _ART_TAG in tags:
        raise ImageIOError(f"path: '{path}' holds art maps, not a TAM; read it with load_art_maps")
    if len(subs) < 2:
        raise ImageIOError(
            f"path: '{path}' holds 1 image; a TAM needs at least 2 levels (one subimage a level)"
        )
    sizes = {img.shape for _, _, img in subs}
    if len(sizes) != 1:
        raise ImageIOError(
            f"path: the levels of '{path}' differ in size or channels: {sorted(sizes)}"
        )
    images = [img for _, _, img in subs]
    if _TAM_TAG in tags:
        images = _place_levels(path, subs)
    return np.stack([as_tone_texture(img, detail_at=detail_at) for img in images])


def _place_levels(path: Path, subs) -> list[np.ndarray]:
    n = len(subs)
    placed: dict[int, np.ndarray] = {}
    for i, (tag, fields, img) in enumerate(subs):
        if tag != _TAM_TAG or "level" not in fields or "levels" not in fields:
            raise ImageIOError(f"path: subimage {i} of '{path}' has no tonekit:tam level marker")
        k, declared = fields["level"], fields["levels"]
        if declared != n:
            raise ImageIOError(f"path: '{path}' declares {declared} levels but holds {n} subimages")
        if not 0 <= k < n or k in placed:
            raise ImageIOError(f"path: level {k} of '{path}' is out of range or repeated")
        placed[k] = img
    return [placed[k] for k in range(n)]


def load_art_maps(path, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> list[np.ndarray]:
    """Load what :func:`write_art_maps` wrote: ``[(V, L, h_m, w_m, 4) float32]``, mip 0 first.

    Every subimage must carry the art-map marker; a missing, repeated or
    inconsistent (mip, row, level) is an :class:`ImageIOError`.
    """
    path, _ = _tam_path(path, "art maps")
    path, subs = _read_subimages(path, max_pixels=max_pixels, what="art maps")
    first_tag, first = subs[0][0], subs[0][1]
    if first_tag != _ART_TAG:
        raise ImageIOError(
            f"path: '{path}' has no tonekit:art-maps marker; a TAM of one mip level is read "
            "with load_tam"
        )
    try:
        mips, rows, n = first["mips"], first["rows"], first["levels"]
    except KeyError:
        raise ImageIOError(f"path: '{path}' has an incomplete tonekit:art-maps marker") from None
    if mips * rows * n != len(subs):
        raise ImageIOError(
            f"path: '{path}' declares {mips} mips x {rows} rows x {n} levels but holds "
            f"{len(subs)} subimages"
        )
    cells: dict[tuple[int, int, int], np.ndarray] = {}
    for i, (tag, fields, img) in enumerate(subs):
        key = tuple(fields.get(f, -1) for f in ("mip", "row", "level"))
        dims = tuple(fields.get(f) for f in ("mips", "rows", "levels"))
        if tag != _ART_TAG or dims != (mips, rows, n):
            raise ImageIOError(f"path: subimage {i} of '{path}' has a different art-map marker")
        m, v, k = key
        if not (0 <= m < mips and 0 <= v < rows and 0 <= k < n) or key in cells:
            raise ImageIOError(
                f"path: subimage {i} of '{path}' (mip {m}, row {v}, level {k}) is out of range "
                "or repeated"
            )
        cells[key] = as_tone_texture(img)
    out = []
    for m in range(mips):
        if len({cells[(m, v, k)].shape for v in range(rows) for k in range(n)}) != 1:
            raise ImageIOError(f"path: the subimages of mip {m} of '{path}' differ in size")
        out.append(np.stack([np.stack([cells[(m, v, k)] for k in range(n)]) for v in range(rows)]))
    return out
