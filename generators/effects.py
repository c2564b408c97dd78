"""X^2-Toon effect textures: hologram, self-shadowing, inverse lighting, dissolve, metallic sheen.

Each texture serves one figure of the X^2-Toon paper (Wolfe and Elliott):
``hologram`` (Fig. 12), ``inverse_lighting`` (Fig. 13), ``self_shadow``
(Figs. 14/15), ``dissolve`` (Fig. 19) and ``metallic_sheen`` (Fig. 20). The
noise-based ones draw their randomness from :mod:`tonekit.generators.noise`;
``hologram``, ``dissolve`` and ``metallic_sheen`` are animated (pass
``frames``) and loop seamlessly (README, "Conventions": animated tone textures).
"""

from __future__ import annotations

import numpy as np

from ._ramp import mix, smoothstep, tone_ramp
from ._registry import Param, register
from ._texture import assemble, tone_detail_grid
from ._validate import as_rng
from .noise import noise_field, noise_frames

_SHADOW = (0.2, 0.2, 0.25)
_LIGHT = (1.0, 1.0, 1.0)

#: Standard deviation of a 2-octave value-noise field (see noise.TYPICAL_STD);
#: used to stretch it to a useful contrast with a fixed, not per-image, gain.
_VALUE2_STD = 0.17


def _hologram_frame(x, d, grain, fine, phase, *, tint, noise, falloff, scanlines, scan, opacity):
    """One hologram frame from its two noise layers and the scan-line phase."""
    h = d.shape[0]
    amount = noise * (1.0 - d) ** falloff
    # Heavy static = per-pixel grain plus a fine lattice noise, stretched to full contrast.
    stat = np.clip(0.5 * grain + 0.5 * (0.5 + (fine - 0.5) / (3 * _VALUE2_STD)), 0.0, 1.0)
    bright = mix(tint, (1.0, 1.0, 1.0), 0.4)
    rgb = mix(np.asarray(tint, np.float32) * 0.3, bright, x)
    mod = (1.0 - amount) + amount * 2.0 * stat
    alpha = opacity * (0.55 + 0.45 * x) * ((1.0 - amount) + amount * np.minimum(1.5 * stat, 1.0))
    if scanlines > 0:
        rows = np.arange(h, dtype=np.float32)[:, None] / h
        lines = 1.0 - scan * (0.5 + 0.5 * np.cos(2 * np.pi * (scanlines * rows - phase)))
        mod = mod * lines
        alpha = alpha * lines
    return assemble(rgb * mod[..., None], alpha)


@register(
    "hologram",
    params=[
        Param("tint", "color", (0.25, 0.85, 1.0), "hologram colour"),
        Param("noise", "float", 1.0, "noise amount at the coarsest detail (D = 0)", low=0, high=1),
        Param(
            "falloff", "float", 1.5, "noise amount is noise * (1 - D) ** falloff", low=0.05, high=20
        ),
        Param(
            "scale", "float", 48.0, "noise cells across the width (high = fine)", low=1, high=1024
        ),
        Param("scanlines", "int", 16, "horizontal scan lines across the height; 0 = none", low=0),
        Param("scan_strength", "float", 0.35, "darkening in the scan lines", low=0, high=1),
        Param("opacity", "float", 0.8, "overall opacity (semi-transparent)", low=0, high=1),
    ],
    summary="hologram: clean tint ramp at full detail, heavy noise as detail falls, scan lines",
    category="effect",
    figure="12",
)
def hologram(
    shape,
    *,
    tint,
    noise,
    falloff,
    scale,
    scanlines,
    scan_strength,
    opacity,
    rng=None,
    frames=None,
):
    """Hologram texture (X^2-Toon Fig. 12).

    Colour is a dark-to-bright ``tint`` ramp along x. The noise amount is
    ``noise * (1 - D) ** falloff``: none at full detail, heaviest at D = 0,
    where colour and alpha are modulated by static (per-pixel grain plus a
    fine lattice noise). ``scanlines`` horizontal lines darken colour and
    alpha. With ``frames`` the static churns and the scan lines scroll one
    period over a seamless loop. The paper drives it with the
    light-direction tone source and the depth attribute map.

    Examples
    --------
    >>> tex = hologram((32, 32), rng=0)
    >>> tex.shape, bool(tex[..., 3].max() <= 0.8 + 1e-6)
    ((32, 32, 4), True)
    """
    x, d = tone_detail_grid(shape)
    gen = as_rng(rng)
    n_frames = 1 if frames is None else frames
    grain = gen.random((n_frames, *shape), dtype=np.float32)
    fine_kw = dict(kind="value", scale=scale, octaves=2, rng=gen)
    fine = noise_frames(shape, n_frames, **fine_kw)
    kw = dict(
        tint=tint,
        noise=noise,
        falloff=falloff,
        scanlines=scanlines,
        scan=scan_strength,
        opacity=opacity,
    )
    out = np.stack(
        [_hologram_frame(x, d, grain[f], fine[f], f / n_frames, **kw) for f in range(n_frames)]
    )
    return out[0] if frames is None else out


@register(
    "self_shadow",
    params=[
        Param("threshold", "float", 0.35, "tone x of the terminator", low=0, high=1),
        Param("softness", "float", 0.0, "terminator width in x at full detail", low=0, high=1),
        Param("soften", "float", 0.2, "extra terminator width at D = 0", low=0, high=1),
        Param("shadow", "color", (0.28, 0.25, 0.4), "shadow colour (the dark side, low x)"),
        Param("light", "color", _LIGHT, "lit colour; white keeps a blended model texture as is"),
    ],
    summary="self-shadowing: sharp shadow terminator on the unlit side, white on the lit side",
    category="effect",
    figure="15",
)
def self_shadow(
    shape,
    *,
    threshold,
    softness,
    soften,
    shadow,
    light,
    rng=None,
):
    """Self-shadowing tone texture (X^2-Toon Figs. 14/15).

    Tone below ``threshold`` gets ``shadow``, above it ``light``, with a
    hard edge at full detail (``softness = 0``); the edge widens by
    ``soften`` toward D = 0 so distant shadows are softer. Meant for the
    ``lambert`` or ``light_direction`` tone source with texture blending on:
    the texture multiplies the model's own colours, so the lit side (white)
    keeps them and the shadow side is tinted.

    Examples
    --------
    >>> tex = self_shadow((4, 21), threshold=0.5)
    >>> bool(tex[0, 9, 0] < 0.5 < tex[0, 11, 0])
    True
    """
    x, d = tone_detail_grid(shape)
    width = softness + soften * (1.0 - d)
    t = smoothstep(threshold - 0.5 * width, threshold + 0.5 * width, x)
    return assemble(mix(shadow, light, t), 1.0)


@register(
    "inverse_lighting",
    params=[
        Param("levels", "int", 3, "cel bands; 0 = smooth ramp", low=0, high=256),
        Param("softness", "float", 0.0, "band edge width, fraction of a band", low=0, high=1),
        Param("shadow", "color", _SHADOW, "colour where the surface is lit (x = 1)"),
        Param("light", "color", _LIGHT, "colour where the surface is unlit (x = 0)"),
    ],
    summary="inverse lighting: the tone ramp reversed, bright at x = 0 and dark at x = 1",
    category="effect",
    figure="13",
)
def inverse_lighting(shape, *, levels, softness, shadow, light, rng=None):
    """Inverse-lighting texture (X^2-Toon Fig. 13).

    A cel (or smooth) ramp read backwards: unlit parts (x = 0) get ``light``,
    fully lit parts ``shadow``, so the model looks lit from the opposite side
    without touching any light.

    Examples
    --------
    >>> tex = inverse_lighting((2, 30))
    >>> bool(tex[0, 0, 0] > tex[0, -1, 0])
    True
    """
    x, _ = tone_detail_grid(shape)
    return assemble(tone_ramp(1.0 - x, shadow, light, levels=levels, softness=softness), 1.0)


def _coverage_ranks(field: np.ndarray) -> np.ndarray:
    """Rank of each texel in [0, 1): thresholding ranks gives an exact covered fraction."""
    flat = field.ravel()
    ranks = np.empty(flat.size, dtype=np.float64)
    ranks[np.argsort(flat, kind="stable")] = np.arange(flat.size) / flat.size
    return ranks.reshape(field.shape)


def _dissolve_frame(ranks, base_rgb, covered, edge_width, edge_color):
    cut = 1.0 - covered
    alpha = (ranks >= cut).astype(np.float32)
    # The glowing rim is the band of covered texels just above the cut; it
    # shrinks to nothing when the texture is fully covered.
    band = min(edge_width, covered, 1.0 - covered)
    edge = ((ranks >= cut) & (ranks < cut + band)).astype(np.float32)
    return assemble(mix(base_rgb, edge_color, edge), alpha)


@register(
    "dissolve",
    params=[
        Param("amount", "float", 0.5, "covered (opaque) fraction of the texture", low=0, high=1),
        Param(
            "scale", "float", 4.0, "noise blobs across the width (low = big blobs)", low=1, high=256
        ),
        Param("octaves", "int", 2, "noise octaves (more = ragged blob edges)", low=1, high=8),
        Param("detail_bias", "float", 0.25, "how much low detail dissolves first", low=0, high=1),
        Param("edge_width", "float", 0.03, "glowing rim, as a fraction of texels", low=0, high=0.5),
        Param("edge_color", "color", (1.0, 0.55, 0.1), "rim colour"),
        Param("shadow", "color", _SHADOW, "colour at x = 0"),
        Param("light", "color", _LIGHT, "colour at x = 1"),
    ],
    summary="dissolve: noise-thresholded alpha in coherent blobs; animated it sweeps 0 -> 1 -> 0",
    category="effect",
    figure="19",
)
def dissolve(
    shape,
    *,
    amount,
    scale,
    octaves,
    detail_bias,
    edge_width,
    edge_color,
    shadow,
    light,
    rng=None,
    frames=None,
):
    """Dissolve texture (X^2-Toon Fig. 19).

    Alpha is 1 where a low-frequency tileable noise field (``scale`` cells
    across, so holes are blobs, not salt and pepper), biased by
    ``detail_bias * D``, ranks in the top ``amount`` of texels, else 0: the
    opaque fraction is exactly ``amount`` and full-detail rows are the last
    to go. The texels at the dissolving edge get ``edge_color``. Colour is
    a smooth shadow-to-light ramp along x.

    With ``frames`` the covered fraction follows ``0.5 - 0.5 cos(2 pi f / F)``:
    0 -> 1 -> 0 over a seamless loop (``amount`` is not used then). The
    noise stays put, so the blobs grow and shrink in place.

    Examples
    --------
    >>> tex = dissolve((32, 32), amount=0.25, rng=0)
    >>> float(tex[..., 3].mean())
    0.25
    """
    x, d = tone_detail_grid(shape)
    field = noise_field(shape, kind="gradient", scale=scale, octaves=octaves, rng=as_rng(rng))
    # Spread the noise to unit variance-ish before biasing, so detail_bias
    # means the same for any octave count.
    field = (field - field.mean()) / max(float(field.std()), 1e-6)
    ranks = _coverage_ranks((1.0 - detail_bias) * field + detail_bias * 4.0 * d)
    base = mix(shadow, light, x)
    if frames is None:
        return _dissolve_frame(ranks, base, amount, edge_width, edge_color)
    covered = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(frames) / frames)
    return np.stack([_dissolve_frame(ranks, base, c, edge_width, edge_color) for c in covered])


def _sheen_frame(
    x, d, offset, *, base, dark, sheen, bands, position, width, spacing, decay, softness, soften
):
    body = mix(dark, base, x**2)  # contrasty metal body: dark until well lit
    edge = softness + soften * (1.0 - d)
    glow = np.zeros_like(x)
    for k in range(bands):
        c = position + offset - k * spacing
        lo, hi = c - 0.5 * width, c + 0.5 * width
        # A flat-topped band with sharp shoulders: metallic, not a soft Phong lobe.
        band = smoothstep(lo - edge, lo + edge, x) * (1.0 - smoothstep(hi - edge, hi + edge, x))
        glow = np.maximum(glow, band * decay**k)
    return assemble(mix(body, sheen, glow), 1.0)


@register(
    "metallic_sheen",
    params=[
        Param("base", "color", (0.55, 0.58, 0.64), "lit metal colour"),
        Param("dark", "color", (0.06, 0.07, 0.09), "unlit metal colour"),
        Param("sheen", "color", (1.0, 1.0, 1.0), "colour of the sheen bands"),
        Param("bands", "int", 2, "number of sheen bands", low=1, high=16),
        Param("position", "float", 0.85, "x of the brightest band (near the light)", low=0, high=1),
        Param("width", "float", 0.08, "band width in x", low=0, high=1),
        Param("spacing", "float", 0.25, "x distance between successive bands", low=0, high=1),
        Param("decay", "float", 0.6, "each further band's strength ratio", low=0, high=1),
        Param("softness", "float", 0.006, "band edge width at full detail", low=0, high=0.5),
        Param("soften", "float", 0.05, "extra edge width at D = 0", low=0, high=0.5),
        Param("sweep", "float", 0.1, "animated: the bands swing +- this much in x", low=0, high=1),
    ],
    summary="metallic sheen: sharp bright bands near the lit end on a contrasty metal ramp",
    category="effect",
    figure="20",
)
def metallic_sheen(
    shape,
    *,
    base,
    dark,
    sheen,
    bands,
    position,
    width,
    spacing,
    decay,
    softness,
    soften,
    sweep,
    rng=None,
    frames=None,
):
    """Metallic-sheen texture (X^2-Toon Fig. 20).

    A contrasty metal ramp (``dark`` to ``base``, quadratic in x) with
    ``bands`` flat-topped bright bands: the first centred on ``position``
    (near the light), each next one ``spacing`` lower in x and ``decay``
    times as strong. Edges are sharp at full detail and soften by ``soften``
    toward D = 0. The paper animates the lights; with ``frames`` the bands
    themselves swing by ``sweep`` in x over a seamless loop.

    Examples
    --------
    >>> tex = metallic_sheen((8, 100), bands=1, position=0.5, width=0.1)
    >>> bool(tex[0, 50, 0] > 0.99 > tex[0, 40, 0])
    True
    """
    x, d = tone_detail_grid(shape)
    kw = dict(
        base=base,
        dark=dark,
        sheen=sheen,
        bands=bands,
        position=position,
        width=width,
        spacing=spacing,
        decay=decay,
        softness=softness,
        soften=soften,
    )
    if frames is None:
        return _sheen_frame(x, d, 0.0, **kw)
    offsets = sweep * np.sin(2 * np.pi * np.arange(frames) / frames)
    return np.stack([_sheen_frame(x, d, float(o), **kw) for o in offsets])
