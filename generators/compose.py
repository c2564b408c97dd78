"""Composition: combine and post-process tone textures.

Two layers:

* plain array functions for Python users -- :func:`blend_along_detail`,
  :func:`apply_alpha_ramp`, :func:`colorize`, :func:`quantize` -- taking
  ``(H, W, 4)`` (or ``(F, H, W, 4)``) float textures;
* registered generators (``blend_detail``, ``alpha_ramp``, ``colorize``,
  ``quantize``) that apply them to the output of other registered
  generators, chosen by name, so recipes and the CLI can compose.

Colour stays sRGB-encoded with straight alpha. Blending across textures
happens on premultiplied colour (so a transparent texel's rgb does not
bleed in), in linear light by default.
"""

from __future__ import annotations

import numpy as np

# The other generator modules are imported first so the registry is complete
# when the ``base``/``top``/``bottom`` choices are computed below (choices
# must be static). Add a new generator module here to make it composable.
from . import effects, gradients, hatching, noise, stipple, xtoon  # noqa: F401
from ._ramp import PALETTE_NAMES, PALETTES, mix, palette_ramp, smoothstep
from ._registry import Param, check_values, defaults_from, get, names, register
from ._texture import detail_axis
from ._validate import ParameterError, as_rng, check_choice, check_texture
from .color import linear_to_srgb, luminance, srgb_to_linear

#: Generators a composition can take as input (everything but the compositions).
SOURCES: tuple[str, ...] = tuple(n for n in names() if get(n).category != "compose")


def _source_param(name: str, default: str, doc: str) -> Param:
    return Param(name, "choice", default, doc, choices=SOURCES)


# The parameters of the array functions, which their generators share: each written once.
_BLEND = [
    Param("curve", "choice", "linear", "transition shape", choices=("linear", "smooth")),
    Param("center", "float", 0.5, "D at the middle of the transition", low=0, high=1),
    Param("width", "float", 1.0, "transition width in D; 0 = hard switch", low=0, high=1),
    Param("space", "choice", "linear", "blend space", choices=("linear", "srgb")),
]
_ALPHA_RAMP = [
    Param("top", "float", 1.0, "ramp value at full detail (row 0)", low=0, high=1),
    Param("bottom", "float", 0.0, "ramp value at the coarsest row", low=0, high=1),
    Param("gamma", "float", 1.0, "ramp follows D ** gamma", low=0.05, high=20),
    Param(
        "mode",
        "choice",
        "multiply",
        "multiply the base alpha or replace it",
        choices=("multiply", "replace"),
    ),
]
_COLORIZE = [
    Param("dark", "color", (0.05, 0.02, 0.15), "colour for black (palette 'custom')"),
    Param("light", "color", (1.0, 0.85, 0.55), "colour for white (palette 'custom')"),
    Param("gamma", "float", 1.0, "luminance is raised to this power first", low=0.05, high=20),
]
#: The palette of the ``colorize`` generator ("custom": its dark and light colours).
_PALETTE = Param(
    "palette",
    "choice",
    "custom",
    "named palette instead of dark/light",
    choices=("custom", *PALETTE_NAMES),
)
_QUANTIZE = [
    # Up to 16-bit: the finest steps an output file of tonekit holds.
    Param("levels", "int", 4, "number of levels", low=2, high=65536),
    Param(
        "mode",
        "choice",
        "value",
        "value: posterise brightness, keep hue; channels: each channel on its own",
        choices=("value", "channels"),
    ),
    Param("alpha", "bool", False, "posterise alpha too"),
]


def _detail_column(tex: np.ndarray) -> np.ndarray:
    """D of every row of ``tex`` shaped to broadcast over ``(..., H, W)``."""
    return detail_axis(tex.shape[-3])[:, None]


@defaults_from(_BLEND)
def detail_weight(d, *, curve: str, center: float, width: float):
    """Weight of the top texture at detail ``d``: 0 below the transition, 1 above.

    The transition is centred on ``center`` and ``width`` wide (``width == 0``:
    a hard step at ``center``); ``curve`` is ``"linear"`` or ``"smooth"``
    (Hermite). The defaults give ``w = D``.
    """
    v = check_values(_BLEND, dict(curve=curve, center=center, width=width))
    curve, center, width = v["curve"], v["center"], v["width"]
    d = np.asarray(d, dtype=np.float32)
    lo, hi = center - 0.5 * width, center + 0.5 * width
    if width == 0:
        return (d >= center).astype(np.float32)
    if curve == "smooth":
        return smoothstep(lo, hi, d)
    return np.clip((d - lo) / (hi - lo), 0.0, 1.0).astype(np.float32)


@defaults_from(_BLEND)
def blend_along_detail(a, b, *, curve: str, center: float, width: float, space: str) -> np.ndarray:
    """Cross-fade texture ``a`` (full detail, top) into ``b`` (coarse, bottom) along D.

    With ``w`` = :func:`detail_weight` of each row, alpha is
    ``w a.a + (1 - w) b.a`` and colour the alpha-weighted mix
    ``(w a.a a.rgb + (1 - w) b.a b.rgb) / alpha`` (plain mix where alpha is 0),
    taken in linear light (``space="linear"``) or on the sRGB values.

    Parameters
    ----------
    a, b : (H, W, 4) or (F, H, W, 4) float arrays of the same shape
    curve, center, width
        Shape of the transition, see :func:`detail_weight`.
    space : {"linear", "srgb"}

    Examples
    --------
    >>> a = np.ones((3, 2, 4), np.float32); b = np.zeros((3, 2, 4), np.float32)
    >>> blend_along_detail(a, b, space="srgb")[:, 0, 3].tolist()
    [1.0, 0.5, 0.0]
    """
    a = check_texture(a, "a")
    b = check_texture(b, "b")
    if a.shape != b.shape:
        raise ParameterError(f"b: expected the shape of a, {a.shape}, got {b.shape}")
    space = check_values(_BLEND, {"space": space})["space"]
    w = detail_weight(_detail_column(a), curve=curve, center=center, width=width)[..., None]
    enc = srgb_to_linear if space == "linear" else (lambda c: c)
    dec = linear_to_srgb if space == "linear" else (lambda c: c)
    pa = enc(a[..., :3]) * a[..., 3:]
    pb = enc(b[..., :3]) * b[..., 3:]
    alpha = w * a[..., 3:] + (1.0 - w) * b[..., 3:]
    straight = w * enc(a[..., :3]) + (1.0 - w) * enc(b[..., :3])
    rgb = np.where(alpha > 1e-6, (w * pa + (1.0 - w) * pb) / np.maximum(alpha, 1e-6), straight)
    out = np.concatenate([dec(rgb), alpha], axis=-1)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


@defaults_from(_ALPHA_RAMP)
def apply_alpha_ramp(tex, *, top: float, bottom: float, gamma: float, mode: str) -> np.ndarray:
    """Put an alpha ramp along the detail axis over ``tex``.

    The ramp is ``r(D) = bottom + (top - bottom) * D ** gamma`` (``top`` at row 0,
    ``bottom`` at the last row). ``mode="multiply"`` scales the existing
    alpha by it, ``"replace"`` overwrites it. Colour is untouched.

    Examples
    --------
    >>> tex = np.full((3, 2, 4), 0.5, np.float32)
    >>> apply_alpha_ramp(tex)[:, 0, 3].tolist()
    [0.5, 0.25, 0.0]
    """
    tex = check_texture(tex)
    v = check_values(_ALPHA_RAMP, dict(top=top, bottom=bottom, gamma=gamma, mode=mode))
    top, bottom, gamma, mode = v["top"], v["bottom"], v["gamma"], v["mode"]
    ramp = bottom + (top - bottom) * _detail_column(tex) ** gamma
    out = tex.copy()
    out[..., 3] = ramp if mode == "replace" else tex[..., 3] * ramp
    return np.clip(out, 0.0, 1.0).astype(np.float32)


@defaults_from(_COLORIZE[2:])  # gamma; plain black to white, unlike the generator's colours
def colorize(
    tex, *, dark=(0.0, 0.0, 0.0), light=(1.0, 1.0, 1.0), palette=None, gamma: float
) -> np.ndarray:
    """Map the luminance of ``tex`` through two colours or a named palette.

    ``t`` is the sRGB-encoded relative luminance (so a grey ``g`` gives
    ``t = g``), raised to ``gamma``; colour becomes ``mix(dark, light, t)``, or
    the palette (``grey``, ``warm``, ``cool``, ``sepia``, ``fire``, ``ice``,
    ``toon``) at ``t``. Alpha is kept.

    Examples
    --------
    >>> grey = np.full((1, 1, 4), 0.5, np.float32)
    >>> [round(v, 3) for v in colorize(grey, dark=(0, 0, 1), light=(1, 0, 0))[0, 0].tolist()]
    [0.5, 0.0, 0.5, 0.5]
    """
    tex = check_texture(tex)
    v = check_values(_COLORIZE, dict(dark=dark, light=light, gamma=gamma))
    dark, light, gamma = v["dark"], v["light"], v["gamma"]
    t = np.clip(linear_to_srgb(luminance(tex[..., :3])), 0.0, 1.0) ** gamma
    if palette is None:
        rgb = mix(dark, light, t)
    else:
        rgb = palette_ramp(t, PALETTES[check_choice(palette, "palette", PALETTE_NAMES)])
    out = np.concatenate([rgb, tex[..., 3:]], axis=-1)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


@defaults_from(_QUANTIZE)
def quantize(tex, *, levels: int, mode: str, alpha: bool) -> np.ndarray:
    """Posterise ``tex`` to ``levels`` evenly spaced values.

    ``q(c) = round(c * (levels - 1)) / (levels - 1)``. ``mode="value"`` applies
    ``q`` to the HSV value (the largest channel) and scales the colour with
    it, so hue and saturation survive and a ramp becomes cel bands;
    ``mode="channels"`` applies ``q`` to each channel (classic posterise,
    hues may shift). Alpha is quantized too when ``alpha=True``. For grey
    textures the two modes agree.

    Examples
    --------
    >>> tex = np.array([[[0.1, 0.4, 0.6, 0.9]]], np.float32)
    >>> [round(v, 3) for v in quantize(tex, levels=3, mode="channels")[0, 0].tolist()]
    [0.0, 0.5, 0.5, 0.9]
    >>> [round(v, 3) for v in quantize(tex, levels=3)[0, 0].tolist()]
    [0.083, 0.333, 0.5, 0.9]
    """
    tex = check_texture(tex)
    v = check_values(_QUANTIZE, dict(levels=levels, mode=mode, alpha=alpha))
    levels, mode, alpha = v["levels"], v["mode"], v["alpha"]
    n = levels - 1

    def q(c):
        return np.rint(np.clip(c, 0.0, 1.0) * n) / n

    out = tex.copy()
    if mode == "channels":
        out[..., :3] = q(tex[..., :3])
    else:
        value = np.clip(tex[..., :3].max(axis=-1, keepdims=True), 0.0, 1.0)
        # Normalise first (the largest channel becomes exactly 1) so the
        # quantized value is reproduced exactly; black stays black.
        hue = np.clip(tex[..., :3], 0.0, 1.0) / np.maximum(value, 1e-6)
        out[..., :3] = np.where(value > 1e-6, hue * q(value), 0.0)
    if alpha:
        out[..., 3] = q(tex[..., 3])
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def _sources(rng, *gens: str, shape) -> list[np.ndarray]:
    """Make each named source texture with its defaults and an independent child RNG."""
    children = as_rng(rng).spawn(len(gens))
    return [get(g)(shape, rng=child) for g, child in zip(gens, children, strict=True)]


@register(
    "blend_detail",
    params=[
        _source_param("top", "cel", "generator shown at full detail (D = 1), its defaults"),
        _source_param("bottom", "hologram", "generator shown at the coarsest detail (D = 0)"),
        *_BLEND,
    ],
    summary="cross-fade two generators along the detail axis (top at D = 1, bottom at D = 0)",
    category="compose",
    figure="18",
)
def blend_detail(
    shape,
    *,
    top,
    bottom,
    curve,
    center,
    width,
    space,
    rng=None,
):
    """Blend the default output of two generators along D, see :func:`blend_along_detail`.

    Examples
    --------
    >>> blend_detail((8, 16), top="cel", bottom="gradient").shape
    (8, 16, 4)
    """
    a, b = _sources(rng, top, bottom, shape=shape)
    return blend_along_detail(a, b, curve=curve, center=center, width=width, space=space)


@register(
    "alpha_ramp",
    params=[
        _source_param("base", "cel", "generator whose output gets the alpha ramp"),
        *_ALPHA_RAMP,
    ],
    summary="a generator's texture with an alpha ramp along the detail axis",
    category="compose",
    figure="10",
)
def alpha_ramp(shape, *, base, top, bottom, gamma, mode, rng=None):
    """Apply :func:`apply_alpha_ramp` to the default output of ``base``.

    Examples
    --------
    >>> float(alpha_ramp((4, 8))[-1, 0, 3])
    0.0
    """
    (tex,) = _sources(rng, base, shape=shape)
    return apply_alpha_ramp(tex, top=top, bottom=bottom, gamma=gamma, mode=mode)


@register(
    "colorize",
    params=[
        _source_param("base", "xtoon_lod", "generator whose luminance is recoloured"),
        *_COLORIZE[:2],
        _PALETTE,
        _COLORIZE[2],
    ],
    summary="recolour a generator's texture: its luminance through two colours or a palette",
    category="compose",
    figure=None,
)
def colorize_generator(
    shape,
    *,
    base,
    dark,
    light,
    palette,
    gamma,
    rng=None,
):
    """Registered as ``colorize``: :func:`colorize` applied to the output of ``base``.

    Examples
    --------
    >>> colorize_generator((4, 8), palette="fire").shape
    (4, 8, 4)
    """
    (tex,) = _sources(rng, base, shape=shape)
    pal = None if palette == "custom" else palette
    return colorize(tex, dark=dark, light=light, palette=pal, gamma=gamma)


@register(
    "quantize",
    params=[
        _source_param("base", "noise", "generator whose output is posterised"),
        *_QUANTIZE,
    ],
    summary="posterise a generator's texture to N levels (cel bands from any ramp)",
    category="compose",
    figure="1",
)
def quantize_generator(shape, *, base, levels, mode, alpha, rng=None):
    """Registered as ``quantize``: :func:`quantize` applied to the output of ``base``.

    Examples
    --------
    >>> len(np.unique(quantize_generator((8, 64), base="gradient", levels=3)[..., 0]))
    3
    """
    (tex,) = _sources(rng, base, shape=shape)
    return quantize(tex, levels=levels, mode=mode, alpha=alpha)


__all__ = [
    "SOURCES",
    "alpha_ramp",
    "apply_alpha_ramp",
    "blend_along_detail",
    "blend_detail",
    "colorize",
    "colorize_generator",
    "detail_weight",
    "quantize",
    "quantize_generator",
]
