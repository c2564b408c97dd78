"""Tonal art maps (Praun et al. 2001) with the X-Toon detail axis kept.

A **TAM** is ``(L, H, W, 4)`` float32, one tone texture-like RGBA image per
tone level (DESIGN.md, 0.2): sRGB colour, straight alpha, in [0, 1];
**level 0 the lightest** (bare paper), level ``L - 1`` the darkest; level
``k`` is drawn to ink coverage ``darkness * k / (L - 1)``, so a renderer
maps tone x to the level position ``(1 - x) * (L - 1)`` and blends the two
nearest levels. The levels are **nested** (every mark of level ``k`` is in
level ``k + 1`` at the same place, so every texel is at least as dark) and
**tile** in both axes (marks wrap around the edges).

Two functions make them, for any generator in :func:`tam_names`
(``hatching``: nested strokes, cross-hatched in the dark levels;
``stipple``: nested blue-noise dots):

``make_tam(name, shape, *, levels, detail, rng=None, **params)``
    The TAM, ``(L, H, W, 4)``, at detail ``detail`` (1 = full detail).
    This is what ``tonekit texture NAME --tam L`` writes, one subimage a level.

``make_art_maps(name, shape, *, levels, detail_rows, rng=None, **params)``
    Everything a renderer uploads: a list with one array per **drawn mip
    level** ``m`` (finest first), each ``(V, L, H >> m, W >> m, 4)`` with
    ``V = detail_rows``. Mip ``m`` is *drawn, not filtered* (Praun's art
    maps): the same marks at half the position and length per level but the
    same stroke width / dot radius in texels, and fewer marks, so each level
    keeps its tone and a receding surface keeps its stroke width in pixels.
    Marks are nested across mips too: a mark drawn at mip ``m + 1`` is drawn
    at mip ``m``. Detail row ``v`` is the TAM at ``D_v = 1 - v / (V - 1)``
    (row 0 full detail, the last row D = 0, as the rows of a tone texture;
    ``V = 1`` is full detail only), drawn by the generator's ``detail_mode``
    (``thin``, ``fade``, ``flatten``, ``transparent``, ``none``, and for stipple ``drop``) and
    ``detail_gamma``. ``make_art_maps(...)[0][v]`` equals
    ``make_tam(..., detail=D_v)`` bit for bit.

The chain halves while both sides are even and the coarser level keeps at
least 16 texels a side (hatching also stops once strokes would be shorter
than twice their width). A 256 x 256 hatching TAM has mips of 256, 128, 64
and 32. Below the last drawn level a renderer filters (upload the drawn
levels over a ``glGenerateMipmap`` chain) or clamps (``GL_TEXTURE_MAX_LEVEL``).

**Sampling contract** (for a ``sampler2DArray`` of ``V * L`` layers, layer
``v * L + k``, mip ``m`` uploaded from ``maps[m]`` reshaped to
``(V * L, h, w, 4)``, row 0 first): at tone x and detail D take the level
position ``t = (1 - x) * (L - 1)`` and row position ``r = (1 - D) * (V - 1)``,
and blend the four taps ``(floor/ceil of r) x (floor/ceil of t)``
bilinearly (two taps when ``V = 1``). Textures repeat (``GL_REPEAT``); the
pattern coordinate picks the texel.

**Registry.** ``tonekit.generators.get(name).tam`` is a :class:`~tonekit.generators.TamSpec`
(``None`` for generators without a TAM) with the TAM's own parameter schema
(``params``: the tone texture's, less ``levels`` and ``wrap``) and a
``summary``; ``Generator.to_json()["tam"]`` carries both, so
``tonekit texture list`` can show them. :func:`tam_names` lists the
generators that have one.
"""

from __future__ import annotations

import numpy as np

from . import _tam
from ._registry import Generator, defaults_from, get, tam_names
from ._tam import TAM_ARGS, TAM_DETAIL, TAM_DETAIL_ROWS, TAM_LEVELS
from ._validate import MAX_PIXELS, ParameterError, as_rng
from .color import luminance

__all__ = [
    "TAM_ARGS",
    "TAM_DETAIL",
    "TAM_DETAIL_ROWS",
    "TAM_LEVELS",
    "make_art_maps",
    "make_tam",
    "tam_darkness",
    "tam_names",
]


def _spec(name: str) -> Generator:
    gen = get(name)
    if gen.tam is None:
        raise ParameterError(
            f"generator {name!r} makes no TAM; generators with a TAM: {', '.join(tam_names())}"
        )
    return gen


def _plan(name: str, shape, levels, rng, params: dict, rows: int = 1):
    gen = _spec(name)
    shape = _tam.check_tam_shape(shape)
    levels = _tam.check_levels(levels)
    texels = rows * levels * shape[0] * shape[1]
    if texels > MAX_PIXELS:
        raise ParameterError(
            f"levels: {rows} detail row(s) x {levels} levels x {shape[1]}x{shape[0]} is "
            f"{texels} texels, over the limit of {MAX_PIXELS}; use fewer levels, rows or texels"
        )
    values = gen.tam.validate(params, owner=name)
    plan = gen.tam.build(shape, levels=levels, rng=as_rng(rng), **values)
    return plan, values


@defaults_from((TAM_LEVELS, TAM_DETAIL))
def make_tam(name: str, shape, *, levels, detail, rng=None, **params) -> np.ndarray:
    """A tonal art map by generator name: ``(levels, H, W, 4)`` float32, lightest level first.

    Parameters
    ----------
    name : str
        A generator with a TAM (:func:`tam_names`: ``hatching``, ``stipple``).
    shape : (int, int)
        ``(H, W)`` of every level, at least 8 a side.
    levels : int
        Number of tone levels ``L`` (:data:`TAM_LEVELS` holds the range).
    detail : float
        Detail value D in [0, 1] the TAM is drawn at (1: full detail).
    rng : None, int or numpy.random.Generator
        Randomness; the same seed gives the same bytes.
    **params
        The generator's TAM parameters (``Generator.tam.params``, listed by
        ``tonekit texture list``); each is validated and an unknown name is
        an error that lists the valid ones.

    Returns
    -------
    ndarray, shape (L, H, W, 4), float32
        sRGB colour, straight alpha. Nested, tileable, level ``k`` at ink
        coverage ``darkness * k / (L - 1)``.

    Examples
    --------
    >>> tam = make_tam("stipple", (32, 32), levels=4, rng=0)
    >>> tam.shape
    (4, 32, 32, 4)
    >>> d = tam_darkness(tam)
    >>> bool(d[0] == 0.0 and (d[1:] > d[:-1]).all())
    True
    """
    detail = _tam.check_detail(detail)
    plan, values = _plan(name, shape, levels, rng, params)
    return _tam.render(plan, 0, detail, values)


@defaults_from((TAM_LEVELS, TAM_DETAIL_ROWS))
def make_art_maps(name: str, shape, *, levels, detail_rows, rng=None, **params) -> list[np.ndarray]:
    """A TAM's drawn mip chain with its detail rows: a list of ``(V, L, H >> m, W >> m, 4)``.

    See the module docstring for the layout and the sampling contract. The
    marks are placed once; every mip level and detail row draws them.

    Parameters
    ----------
    name, shape, levels, rng, **params
        As for :func:`make_tam`.
    detail_rows : int
        ``V``, the number of detail rows (:data:`TAM_DETAIL_ROWS` holds the range):
        row ``v`` is drawn at ``D = 1 - v / (V - 1)``; 1 gives full detail only.

    Returns
    -------
    list of ndarray
        Item ``m`` is mip level ``m`` (item 0 at ``(H, W)``), shape
        ``(V, L, H >> m, W >> m, 4)``, float32.

    Examples
    --------
    >>> maps = make_art_maps("hatching", (64, 64), levels=3, detail_rows=2, rng=0)
    >>> [m.shape for m in maps]
    [(2, 3, 64, 64, 4), (2, 3, 32, 32, 4), (2, 3, 16, 16, 4)]
    >>> bool((maps[0][0] == make_tam("hatching", (64, 64), levels=3, rng=0)).all())
    True
    >>> float(maps[0][1, ..., 3].max())  # the D = 0 row of 'transparent' hatching
    0.0
    """
    detail_rows = _tam.check_detail_rows(detail_rows)
    plan, values = _plan(name, shape, levels, rng, params, rows=detail_rows)
    return _tam.art_maps(plan, detail_rows, values)


def tam_darkness(tam) -> np.ndarray:
    """Mean darkness ``1 - luminance`` of each TAM level (colour only, alpha ignored).

    ``tam`` is ``(L, H, W, 4)`` (or ``(..., H, W, 4)``: the mean is over the
    last two image axes). Luminance is relative (linear light), so with the
    default near-black ink a level's darkness is about its ink coverage.

    Examples
    --------
    >>> tam = make_tam("hatching", (32, 32), levels=3, darkness=0.6, rng=1)
    >>> [round(float(d), 1) for d in tam_darkness(tam)]
    [0.0, 0.3, 0.6]
    """
    arr = np.asarray(tam)
    if arr.ndim < 3 or arr.shape[-1] != 4 or not np.issubdtype(arr.dtype, np.floating):
        raise ParameterError(
            f"tam: expected an (L, H, W, 4) float array, got shape {arr.shape} of {arr.dtype}"
        )
    return 1.0 - luminance(arr).mean(axis=(-2, -1))
