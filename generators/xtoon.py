"""The classic X-Toon textures (Barla, Thollot, Markosian, NPAR 2006).

Each texture is meant for one attribute map (the renderer's D source):

==================  ======================  ==========================================
generator           D source                effect
==================  ======================  ==========================================
``xtoon_lod``       ``depth``               level of abstraction falls with distance
``xtoon_aerial``    ``depth``               aerial perspective: fade to the background
``xtoon_backlight`` ``orientation``         rim light near the silhouette
``xtoon_highlight`` ``highlight``           plastic or metal specular highlight
``xtoon_ghost``     ``orientation``         opacity driven by the near-silhouette value
==================  ======================  ==========================================

Row 0 is D = 1 (full detail / facing / inside the highlight), the last row
D = 0.
"""

from __future__ import annotations

import numpy as np

from ._ramp import desaturate as _desaturate
from ._ramp import mix, smoothstep, tone_ramp
from ._registry import Param, check_values, defaults_from, register
from ._texture import assemble, detail_axis, tone_axis, tone_detail_grid
from ._validate import ParameterError, check_number
from .color import linear_to_srgb, srgb_to_linear

_SHADOW = (0.2, 0.2, 0.25)
_LIGHT = (1.0, 1.0, 1.0)
_LOD_MODES = ("bands", "blur", "flatten")


def _ramp_array(ramp) -> np.ndarray:
    arr = np.asarray(ramp, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] not in (3, 4) or arr.shape[0] < 1:
        raise ParameterError(f"ramp: expected a (W, 3) or (W, 4) array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or arr.min() < 0 or arr.max() > 1:
        raise ParameterError("ramp: expected finite values in [0, 1]")
    if arr.shape[1] == 3:
        arr = np.concatenate([arr, np.ones((arr.shape[0], 1), np.float32)], axis=1)
    return arr


def _blur_rows(ramp: np.ndarray, sigmas: np.ndarray) -> np.ndarray:
    """Gaussian-blur ``ramp`` (W, C) once per sigma, all rows in one FFT.

    Edges are extended with the end values (``mode="nearest"``) far enough
    (3 sigma) that the circular FFT convolution does not wrap.
    """
    w = ramp.shape[0]
    pad = int(np.ceil(3.0 * float(sigmas.max(initial=0.0)))) + 1
    padded = np.pad(ramp.astype(np.float64), ((pad, pad), (0, 0)), mode="edge")
    n = padded.shape[0]
    spectrum = np.fft.rfft(padded, axis=0)
    freqs = np.fft.rfftfreq(n)
    transfer = np.exp(-2.0 * np.pi**2 * sigmas[:, None].astype(np.float64) ** 2 * freqs**2)
    rows = np.fft.irfft(spectrum[None] * transfer[..., None], n=n, axis=1)
    # A sampled Gaussian transfer rings slightly on hard band edges when sigma is
    # under a pixel; a true blur never leaves the ramp's range, so clip to it.
    rows = np.clip(rows[:, pad : pad + w], ramp.min(axis=0), ramp.max(axis=0))
    return rows.astype(np.float32)


#: How :func:`lod_from_ramp` (and so ``xtoon_lod``) simplifies the rows, and how fast.
_LOD_PARAMS = [
    Param(
        "mode",
        "choice",
        "bands",
        "how rows are simplified toward D = 0: fewer bands, blur, or flattened contrast",
        choices=_LOD_MODES,
    ),
    Param("falloff", "float", 1.0, "detail weight is D ** falloff", low=0.05, high=20),
]


@defaults_from(_LOD_PARAMS)
def lod_from_ramp(ramp, height: int, *, mode: str, falloff: float, levels=None):
    """Build an X-Toon LOD texture from any 1D ramp.

    Row 0 (D = 1) is ``ramp`` unchanged; each row below is a simplified copy
    and the last row (D = 0) is flat, the mean colour of the ramp (averaged
    in linear light, alpha weighted). The detail weight of a row is
    ``w = D ** falloff``.

    Parameters
    ----------
    ramp : (W, 3) or (W, 4) array
        The full-detail ramp, sRGB colour, column 0 unlit.
    height : int
        Number of rows.
    mode : {"bands", "blur", "flatten"}
        ``bands``: cut the tone axis into ``1 + round((levels - 1) * w)``
        equal segments, each replaced by its mean colour, so rows lose bands
        toward D = 0. ``blur``: Gaussian blur whose width grows as w falls,
        then pulled toward the mean. ``flatten``: contrast reduction,
        ``mix(ramp, mean, 1 - w)``.
    falloff : float
        Exponent shaping how fast detail is lost (> 1 keeps detail longer).
    levels : int, optional
        Segments just below the top row in ``bands`` mode; default: the number of
        distinct colours in ``ramp`` (capped at its width).

    Returns
    -------
    (height, W, 4) float32 texture.

    Examples
    --------
    >>> ramp = np.repeat(np.linspace(0, 1, 4, dtype=np.float32), 4)[:, None].repeat(3, 1)
    >>> tex = lod_from_ramp(ramp, 4)
    >>> [len(np.unique(row[:, 0])) for row in tex]
    [4, 3, 2, 1]
    """
    ramp = _ramp_array(ramp)
    height = int(check_number(height, "height", low=1, integer=True))
    v = check_values(_LOD_PARAMS, dict(mode=mode, falloff=falloff))
    mode, falloff = v["mode"], v["falloff"]
    w_cols = ramp.shape[0]
    if levels is None:
        levels = min(len(np.unique(ramp, axis=0)), w_cols)
    levels = int(check_number(levels, "levels", low=1, high=max(w_cols, 1), integer=True))

    # Average in linear light with alpha weighting, so transparent columns do
    # not drag the mean colour toward their (invisible) rgb.
    lin = srgb_to_linear(ramp[:, :3])
    a = ramp[:, 3:4]
    premul = np.concatenate([lin * a, a], axis=1)

    def unpremul(p):
        alpha = p[..., 3:4]
        rgb = np.where(alpha > 1e-6, p[..., :3] / np.maximum(alpha, 1e-6), lin.mean(0))
        return np.concatenate([linear_to_srgb(rgb), alpha], axis=-1)

    mean = premul.mean(axis=0)
    weights = detail_axis(height) ** falloff
    out = np.empty((height, w_cols, 4), dtype=np.float32)
    if mode == "blur":
        blurred = _blur_rows(premul, (1.0 - weights) * w_cols / 4.0)
    for r, w in enumerate(weights):
        if w >= 1.0:
            out[r] = ramp
            continue
        if mode == "bands":
            k = 1 + int(round((levels - 1) * w))
            # Segment j holds columns whose x lies in [j/k, (j+1)/k), as cel bands do.
            x = tone_axis(w_cols)
            seg = np.minimum((x * k).astype(np.int64), k - 1)
            sums = np.stack([np.bincount(seg, premul[:, c], minlength=k) for c in range(4)], 1)
            counts = np.bincount(seg, minlength=k)[:, None]
            # An empty segment (ramp narrower than k) borrows the global mean.
            seg_mean = np.where(counts > 0, sums / np.maximum(counts, 1), mean)
            row = seg_mean[seg].astype(np.float32)
        elif mode == "blur":
            row = blurred[r] + (mean - blurred[r]) * (1.0 - w) ** 2
        else:
            row = premul + (mean - premul) * (1.0 - w)
        out[r] = unpremul(row)
    return np.clip(out, 0.0, 1.0)


@register(
    "xtoon_lod",
    params=[
        Param(
            "ramp",
            "choice",
            "cel",
            "full-detail ramp: cel bands or a smooth gradient",
            choices=("cel", "smooth"),
        ),
        Param("levels", "int", 6, "cel bands at full detail (segments below it)", low=1, high=256),
        Param("softness", "float", 0.0, "cel band edge width, fraction of a band", low=0, high=1),
        Param("shadow", "color", _SHADOW, "colour at x = 0"),
        Param("light", "color", _LIGHT, "colour at x = 1"),
        *_LOD_PARAMS,
    ],
    summary="X-Toon level of abstraction: full ramp at D = 1, simplified to the mean tone at D = 0",
    category="xtoon",
    figure="18",
)
def xtoon_lod(
    shape,
    *,
    ramp,
    levels,
    softness,
    shadow,
    light,
    mode,
    falloff,
    rng=None,
):
    """X-Toon LOD texture (use with the ``depth`` attribute map).

    The full-detail row is a cel ramp with ``levels`` bands (or a smooth
    ramp); rows are simplified toward D = 0 by :func:`lod_from_ramp`, so
    distant parts lose their shading bands and end in the flat mean tone.
    For a ramp of your own, call :func:`lod_from_ramp` directly.

    Examples
    --------
    >>> tex = xtoon_lod((16, 64), levels=5)
    >>> len(np.unique(tex[0, :, 0])), len(np.unique(tex[-1, :, 0]))
    (5, 1)
    """
    h, w = shape
    x = tone_axis(w)
    row = tone_ramp(x, shadow, light, levels=levels if ramp == "cel" else 0, softness=softness)
    return lod_from_ramp(row, h, mode=mode, falloff=falloff, levels=min(levels, w))


@register(
    "xtoon_aerial",
    params=[
        Param("shadow", "color", (0.45, 0.12, 0.06), "near colour at x = 0"),
        Param("light", "color", (1.0, 0.78, 0.38), "near colour at x = 1"),
        Param("background", "color", (0.80, 0.84, 0.90), "colour distant parts fade into"),
        Param("levels", "int", 0, "cel bands of the near ramp; 0 = smooth", low=0, high=256),
        Param("desaturate", "float", 1.0, "saturation removed at D = 0", low=0, high=1),
        Param("strength", "float", 1.0, "mix toward the background at D = 0", low=0, high=1),
        Param("falloff", "float", 1.0, "haze is (1 - D) ** (1 / falloff)", low=0.05, high=20),
    ],
    summary="X-Toon aerial perspective: colours desaturate and fade to the background as D falls",
    category="xtoon",
    figure="18",
)
def xtoon_aerial(
    shape,
    *,
    shadow,
    light,
    background,
    levels,
    desaturate,
    strength,
    falloff,
    rng=None,
):
    """X-Toon aerial perspective texture (use with the ``depth`` attribute map).

    Row 0 is the near ramp. As D falls, with ``haze = (1 - D) ** (1 / falloff)``,
    the colour is first desaturated by ``desaturate * haze`` (toward the grey
    of equal luminance), then mixed toward ``background`` by
    ``strength * haze`` -- the in-scattering model of aerial perspective.
    The distance to the background falls steadily. Saturation falls steadily
    toward a grey haze; toward a tinted haze of a hue opposite to the near
    colours (orange land, blue sky: the default) the mix passes close to
    grey before taking on the haze's own, low, saturation in the last rows,
    as distant hills do.

    Examples
    --------
    >>> tex = xtoon_aerial((8, 16))
    >>> np.allclose(tex[-1, :, :3], (0.80, 0.84, 0.90), atol=1e-6)
    True
    """
    x, d = tone_detail_grid(shape)
    haze = (1.0 - d) ** (1.0 / falloff)
    near = tone_ramp(x, shadow, light, levels=levels)
    faded = _desaturate(near, desaturate * haze)
    return assemble(mix(faded, background, strength * haze), 1.0)


@register(
    "xtoon_backlight",
    params=[
        Param("shadow", "color", (0.15, 0.15, 0.22), "diffuse colour at x = 0"),
        Param("light", "color", (0.75, 0.75, 0.8), "diffuse colour at x = 1"),
        Param("rim", "color", (1.0, 0.95, 0.75), "rim (back-light) colour near the silhouette"),
        Param("levels", "int", 2, "cel bands of the diffuse ramp; 0 = smooth", low=0, high=256),
        Param("width", "float", 0.3, "rim covers D below this value", low=0, high=1),
        Param("softness", "float", 0.1, "rim edge width in D", low=0, high=1),
        Param(
            "side",
            "choice",
            "all",
            "where the rim shows: everywhere, only on the unlit side, or only the lit side",
            choices=("all", "shadow", "light"),
        ),
    ],
    summary="X-Toon back-lighting: a rim colour where D is low (near the silhouette)",
    category="xtoon",
    figure=None,
)
def xtoon_backlight(
    shape,
    *,
    shadow,
    light,
    rim,
    levels,
    width,
    softness,
    side,
    rng=None,
):
    """X-Toon back-lighting texture.

    Meant for the ``orientation`` attribute map ``D = |n.v| ** r``: D is low
    near the silhouette, where this texture puts ``rim``; facing parts (high
    D) get the diffuse ramp. ``width`` is the D below which the rim shows and
    ``softness`` the width of its edge. ``side="shadow"`` confines the rim to
    the unlit half of the tone axis, the classic back-light look.

    Examples
    --------
    >>> tex = xtoon_backlight((20, 8), width=0.3, softness=0.0)
    >>> bool(np.allclose(tex[-1, :, :3], (1.0, 0.95, 0.75))), bool(tex[0, 0, 0] < 0.5)
    (True, True)
    """
    x, d = tone_detail_grid(shape)
    base = tone_ramp(x, shadow, light, levels=levels)
    rim_w = 1.0 - smoothstep(width - 0.5 * softness, width + 0.5 * softness, d)
    if width <= 0.0:
        rim_w = np.zeros_like(rim_w)
    if side == "shadow":
        rim_w = rim_w * (1.0 - smoothstep(0.4, 0.6, x))
    elif side == "light":
        rim_w = rim_w * smoothstep(0.4, 0.6, x)
    return assemble(mix(base, rim, rim_w), 1.0)


@register(
    "xtoon_highlight",
    params=[
        Param(
            "material",
            "choice",
            "plastic",
            "plastic: one white highlight; metal: dark/light bands, hard contrast",
            choices=("plastic", "metal"),
        ),
        Param("base", "color", (0.80, 0.12, 0.10), "lit diffuse colour (x = 1)"),
        Param("shadow", "color", (0.20, 0.03, 0.04), "unlit colour (x = 0)"),
        Param("highlight", "color", (1.0, 1.0, 1.0), "highlight colour"),
        Param("threshold", "float", 0.8, "highlight covers D above this value", low=0, high=1),
        Param("softness", "float", 0.02, "highlight edge width in D", low=0, high=1),
        Param("bands", "int", 3, "metal only: dark/light reflection bands", low=1, high=64),
    ],
    summary="X-Toon specular highlight (plastic or metal), sharp-edged at high D",
    category="xtoon",
    figure=None,
)
def xtoon_highlight(
    shape,
    *,
    material,
    base,
    shadow,
    highlight,
    threshold,
    softness,
    bands,
    rng=None,
):
    """X-Toon highlight texture (use with the ``highlight`` attribute map).

    D is the specular term ``|v.reflect(-l, n)| ** s``, so the rows at the
    top (D near 1) are inside the highlight. ``plastic``: a smooth diffuse
    ramp along x with a hard-edged white highlight for ``D > threshold``.
    ``metal``: the diffuse ramp is replaced by alternating dark and light
    bands along D (anisotropic reflections of a metal), multiplied by a
    strong tone ramp, under the same highlight.

    Examples
    --------
    >>> tex = xtoon_highlight((32, 16), softness=0.0)
    >>> bool(np.allclose(tex[0, :, :3], 1.0)), bool(tex[-1, -1, 1] < 0.5)
    (True, True)
    """
    x, d = tone_detail_grid(shape)
    if material == "plastic":
        body = mix(shadow, base, x)
    else:
        # Sharp alternating reflection bands in D below the highlight, brighter
        # toward the highlight; x adds a hard dark-to-light contrast.
        phase = np.clip(d / max(threshold, 1e-6), 0.0, 1.0) * bands
        stripes = smoothstep(0.45, 0.55, np.abs((phase % 1.0) - 0.5) * 2.0)
        glow = 0.35 + 0.65 * np.clip(d / max(threshold, 1e-6), 0.0, 1.0)
        tone = smoothstep(0.2, 0.8, x)
        t = np.clip(stripes * glow * (0.3 + 0.7 * tone), 0.0, 1.0)
        # Light bands reflect part of the highlight colour: metal mirrors its light.
        body = mix(mix(shadow, base, t), highlight, 0.4 * t * t)
    w = smoothstep(threshold - 0.5 * softness, threshold + 0.5 * softness, d)
    if threshold >= 1.0 and softness == 0.0:
        w = np.zeros_like(w)
    return assemble(mix(body, highlight, w), 1.0)


@register(
    "xtoon_ghost",
    params=[
        Param("shadow", "color", (0.25, 0.45, 0.75), "colour at x = 0"),
        Param("light", "color", (0.85, 0.95, 1.0), "colour at x = 1"),
        Param(
            "mode",
            "choice",
            "xray",
            "xray: silhouettes opaque, facing parts clear; fade: silhouettes fade out",
            choices=("xray", "fade"),
        ),
        Param("alpha_min", "float", 0.0, "alpha at the transparent end", low=0, high=1),
        Param("alpha_max", "float", 1.0, "alpha at the opaque end", low=0, high=1),
        Param("gamma", "float", 1.0, "shape of the alpha curve in D", low=0.05, high=20),
    ],
    summary="X-Toon near-silhouette opacity: alpha driven by D (meant for the orientation map)",
    category="xtoon",
    figure=None,
)
def xtoon_ghost(
    shape,
    *,
    shadow,
    light,
    mode,
    alpha_min,
    alpha_max,
    gamma,
    rng=None,
):
    """Opacity from the near-silhouette value.

    Meant for the ``orientation`` attribute map ``D = |n.v| ** r`` (D = 1
    facing the eye, D = 0 at the silhouette). ``mode="xray"``: alpha rises
    toward the silhouette, ``alpha = mix(alpha_max, alpha_min, D ** gamma)``,
    a see-through body with solid outlines; ``mode="fade"`` reverses it,
    ``alpha = mix(alpha_min, alpha_max, D ** gamma)``, so the silhouette
    dissolves into the background. Colour is a smooth ramp along x.

    Examples
    --------
    >>> tex = xtoon_ghost((3, 4))
    >>> [float(a) for a in tex[:, 0, 3]]
    [0.0, 0.5, 1.0]
    """
    x, d = tone_detail_grid(shape)
    t = d**gamma
    alpha = (
        alpha_max + (alpha_min - alpha_max) * t
        if mode == "xray"
        else alpha_min + (alpha_max - alpha_min) * t
    )
    return assemble(mix(shadow, light, x), alpha)


__all__ = [
    "lod_from_ramp",
    "xtoon_aerial",
    "xtoon_backlight",
    "xtoon_ghost",
    "xtoon_highlight",
    "xtoon_lod",
]
