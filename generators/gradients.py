"""Colour and alpha ramps: gradients, the transparent gradient (Fig. 10), cel bands (Fig. 1).

These are the simplest tone textures: a 1D ramp along the tone axis x,
optionally varied along the detail axis D. All follow the contract of
:mod:`tonekit.generators._texture` (column 0 unlit, row 0 full detail).
"""

from __future__ import annotations

import numpy as np

from ._ramp import PALETTE_NAMES, PALETTES, cel_levels, mix, palette_ramp, tone_ramp
from ._registry import Param, register
from ._texture import assemble, tone_detail_grid
from .color import linear_to_srgb, srgb_to_linear

_SHADOW = (0.2, 0.2, 0.25)
_LIGHT = (1.0, 1.0, 1.0)


def _axis_parameter(shape, axis: str) -> np.ndarray:
    """Ramp parameter t in [0, 1]: x (unlit -> lit), y (full detail -> coarsest), or both."""
    x, d = tone_detail_grid(shape)
    if axis == "x":
        return np.array(x)
    if axis == "y":
        return 1.0 - d
    return 0.5 * (x + (1.0 - d))


@register(
    "gradient",
    params=[
        Param("start", "color", (0.0, 0.0, 0.0, 1.0), "colour and alpha at t = 0", alpha=True),
        Param("end", "color", (1.0, 1.0, 1.0, 1.0), "colour and alpha at t = 1", alpha=True),
        Param(
            "palette",
            "choice",
            "custom",
            "named multi-stop colour ramp; 'custom' uses start/end colours "
            "(alpha always ramps from start's alpha to end's)",
            choices=("custom", *PALETTE_NAMES),
        ),
        Param(
            "axis",
            "choice",
            "x",
            "ramp direction: x = unlit to lit, y = full detail (top) to coarsest, both = diagonal",
            choices=("x", "y", "both"),
        ),
        Param("gamma", "float", 1.0, "t is raised to this power before lookup", low=0.05, high=20),
        Param(
            "space",
            "choice",
            "srgb",
            "interpolate start/end in sRGB values or in linear light",
            choices=("srgb", "linear"),
        ),
        Param("reverse", "bool", False, "run the ramp from end to start"),
    ],
    summary="multi-stop colour and alpha ramp along x, the detail axis, or both",
    category="gradient",
    figure="2",
)
def gradient(
    shape,
    *,
    start,
    end,
    palette,
    axis,
    gamma,
    space,
    reverse,
    rng=None,
):
    """Colour and alpha ramp.

    Parameters
    ----------
    shape : (int, int)
        ``(height, width)`` of the texture.
    start, end : RGBA tuple
        Colour and alpha at the two ends of the ramp (``t = 0`` and ``t = 1``).
    palette : str
        ``"custom"`` (start to end) or a named multi-stop palette (``grey``,
        ``warm``, ``cool``, ``sepia``, ``fire``, ``ice``, ``toon``). With a
        palette only the alpha of ``start``/``end`` is used.
    axis : {"x", "y", "both"}
        ``x``: along the tone axis; ``y``: from full detail (row 0) to the
        coarsest row; ``both``: diagonal, ``t = (x + 1 - D) / 2``.
    gamma : float
        ``t ** gamma`` is looked up; above 1 stretches the start colour.
    space : {"srgb", "linear"}
        Interpolation space of ``start``/``end`` (palettes are sRGB stops).
    reverse : bool
        Swap the ends of the ramp.
    rng : ignored
        Accepted for the common generator signature; the ramp is deterministic.

    Returns
    -------
    (H, W, 4) float32 tone texture.

    Examples
    --------
    >>> tex = gradient((8, 16), palette="warm", start=(0, 0, 0, 0.2))
    >>> tex.shape, round(float(tex[0, 0, 3]), 3)
    ((8, 16, 4), 0.2)
    """
    t = _axis_parameter(shape, axis)
    if reverse:
        t = 1.0 - t
    t = np.clip(t, 0.0, 1.0) ** gamma
    start4 = np.asarray(start, dtype=np.float32)
    end4 = np.asarray(end, dtype=np.float32)
    if palette != "custom":
        rgb = palette_ramp(t, PALETTES[palette])
    elif space == "linear":
        rgb = linear_to_srgb(mix(srgb_to_linear(start4[:3]), srgb_to_linear(end4[:3]), t))
    else:
        rgb = mix(start4[:3], end4[:3], t)
    alpha = start4[3] + (end4[3] - start4[3]) * t
    return assemble(rgb, alpha)


@register(
    "transparent_gradient",
    params=[
        Param("shadow", "color", (0.1, 0.1, 0.12), "colour at the unlit end (x = 0)"),
        Param("light", "color", (0.95, 0.95, 0.95), "colour at the lit end (x = 1)"),
        Param("levels", "int", 0, "cel bands of the tone ramp; 0 = smooth", low=0, high=256),
        Param("softness", "float", 0.0, "band edge width as a fraction of a band", low=0, high=1),
        Param("alpha_top", "float", 1.0, "alpha at full detail (row 0, D = 1)", low=0, high=1),
        Param("alpha_bottom", "float", 0.0, "alpha at the coarsest row (D = 0)", low=0, high=1),
        Param("gamma", "float", 1.0, "alpha follows D ** gamma between the two", low=0.05, high=20),
    ],
    summary="tone ramp along x whose alpha falls with detail: opaque at D = 1, clear at D = 0",
    category="gradient",
    figure="10",
)
def transparent_gradient(
    shape,
    *,
    shadow,
    light,
    levels,
    softness,
    alpha_top,
    alpha_bottom,
    gamma,
    rng=None,
):
    """The transparent tone-detail texture of X^2-Toon Fig. 10.

    Colour is a shadow-to-light ramp along x; alpha depends on the detail
    only: ``alpha = alpha_bottom + (alpha_top - alpha_bottom) * D ** gamma``.
    With the defaults alpha is opaque at full detail, fully transparent at
    D = 0 and 0.5 at half detail (the Fig. 9 set-up). With the depth or
    angle attribute map, far or grazing parts of a model fade out (Figs. 3, 4).

    Parameters
    ----------
    shape : (int, int)
        ``(height, width)``.
    shadow, light : RGB tuple
        Ramp colours at x = 0 and x = 1.
    levels : int
        0 for a smooth ramp, otherwise that many cel bands.
    softness : float
        Band edge width (fraction of a band) when ``levels > 0``.
    alpha_top, alpha_bottom : float
        Alpha at D = 1 (row 0) and D = 0 (last row); swap them to make
        coarse parts opaque instead. Alpha is monotonic along D either way.
    gamma : float
        Shape of the alpha curve in D.
    rng : ignored

    Examples
    --------
    >>> tex = transparent_gradient((5, 8))
    >>> [round(float(a), 2) for a in tex[:, 0, 3]]
    [1.0, 0.75, 0.5, 0.25, 0.0]
    """
    x, d = tone_detail_grid(shape)
    rgb = tone_ramp(x, shadow, light, levels=levels, softness=softness)
    alpha = alpha_bottom + (alpha_top - alpha_bottom) * d**gamma
    return assemble(rgb, alpha)


@register(
    "cel",
    params=[
        Param("levels", "int", 3, "number of tone bands", low=2, high=256),
        Param(
            "softness", "float", 0.0, "edge width as a fraction of a band; 0 = hard", low=0, high=1
        ),
        Param("shadow", "color", _SHADOW, "colour of the darkest band (x = 0)"),
        Param("light", "color", _LIGHT, "colour of the brightest band (x = 1)"),
    ],
    summary="classic cel shading: N flat bands from the shadow colour to the light colour",
    category="gradient",
    figure="1",
)
def cel(shape, *, levels, softness, shadow, light, rng=None):
    """Classic toon (cel) ramp, the same in every row.

    The tone axis is cut into ``levels`` equal bands; band ``k`` has colour
    ``mix(shadow, light, k / (levels - 1))``. With ``softness == 0`` a texture
    at least ``levels + 1`` columns wide holds exactly ``levels`` distinct
    colours; ``softness`` widens each edge into a smooth transition.

    Parameters
    ----------
    shape : (int, int)
        ``(height, width)``.
    levels : int
        Number of bands (>= 2).
    softness : float
        Edge width as a fraction of a band, in [0, 1].
    shadow, light : RGB tuple
        Colours of the darkest and brightest band.
    rng : ignored

    Examples
    --------
    >>> tex = cel((4, 30), levels=3)
    >>> len(np.unique(tex[0, :, 0]))
    3
    """
    x, _ = tone_detail_grid(shape)
    return assemble(mix(shadow, light, cel_levels(x, levels, softness)), 1.0)
