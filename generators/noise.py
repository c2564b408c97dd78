"""Procedural noise: tileable, loopable fields and noise tone textures.

Low-level arrays
    :func:`noise_field` — one ``(H, W)`` float32 field in [0, 1].
    :func:`noise_frames` — ``(F, H, W)``, looping seamlessly (frame F == frame 0).

Registered generator (category ``noise``)
    ``noise`` — the field thresholded against the tone ramp, with a column
    mean luminance that never falls along x; the detail axis fades the noise
    (or its fine octaves); animated with ``frames=``. See :func:`noise`.

Kinds: ``"value"``, ``"gradient"`` (Perlin), ``"simplex"`` (on a triangular
lattice so it can tile), ``"worley"`` (cellular, F1 distance) and ``"white"``.

Normalisation (deterministic, never per-image): every octave is divided by
the exact supremum of its kind, giving a signed layer in [-1, 1]; fBm sums
layers with weights ``gain**k`` and divides by the weight sum; the result is
mapped to [0, 1] by ``0.5 + 0.5 * s``. Fields therefore never clip and are
comparable across seeds and sizes, but a single gradient/simplex octave uses
the middle of the range (standard deviation 0.15-0.3, see
:data:`TYPICAL_STD`); stretch it downstream if you need full contrast.
Simplex features look about twice as fine as gradient ones at the same
``scale`` (its kernel reaches only the neighbouring vertices).
Worley's layer is ``2 * F1 / F1_max - 1`` (F1_max = 1.097 cells), so
``noise_field(kind="worley")`` is the F1 distance scaled to [0, 1].
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ._noise_lattice import SQRT3_2, SimplexBlocks, _Octave
from ._noise_tone import equalise, fit_tone, luminance_lut
from ._registry import Param, check_values, defaults_from, register
from ._texture import assemble, tone_detail_grid
from ._validate import ParameterError, as_rng, check_frames, check_shape

KINDS = ("value", "gradient", "simplex", "worley", "white")

#: Standard deviation of a single-octave field of each kind at ``scale=8``
#: (measured over seeds on 1024^2 fields; value noise varies most with the
#: seed). Documentation and rough standardisation only; fBm octaves lower it.
TYPICAL_STD = {"value": 0.28, "gradient": 0.155, "simplex": 0.27, "worley": 0.155, "white": 0.289}

MAX_SCALE = 4096.0
MAX_OCTAVES = 12


#: The noise field's parameters (:func:`noise_field`, :func:`noise_frames`); the texture's
#: (:func:`noise`) are these with the ranges a tone texture uses, and more octaves.
_FIELD_PARAMS = [
    Param("kind", "choice", "gradient", "noise kind", choices=KINDS),
    Param(
        "scale",
        "float",
        8.0,
        "lattice cells across the width (rounded when wrap)",
        low=0.0,
        low_open=True,
        high=MAX_SCALE,
    ),
    Param("octaves", "int", 1, "fBm octaves", low=1, high=MAX_OCTAVES),
    Param(
        "lacunarity",
        "float",
        2.0,
        "frequency ratio between octaves",
        low=1.0,
        low_open=True,
        high=8.0,
    ),
    Param(
        "gain", "float", 0.5, "amplitude ratio between octaves", low=0.0, low_open=True, high=1.0
    ),
    Param("ridged", "bool", False, "ridged multifractal instead of plain fBm"),
    Param("wrap", "bool", True, "noise field tiles along x and y"),
]
_FIELD = {p.name: p for p in _FIELD_PARAMS}


def _check_common(shape, kind, scale, octaves, lacunarity, gain, ridged, wrap):
    v = check_values(_FIELD_PARAMS, {k: x for k, x in locals().items() if k in _FIELD})
    shape = check_shape(shape)
    kind, scale, octaves, lacunarity = v["kind"], v["scale"], v["octaves"], v["lacunarity"]
    if scale * lacunarity ** (octaves - 1) > MAX_SCALE:
        raise ParameterError(
            f"octaves: scale {scale:g} * lacunarity {lacunarity:g}^{octaves - 1} exceeds "
            f"{MAX_SCALE:g} cells; use fewer octaves or a smaller scale"
        )
    return shape, kind, scale, octaves, lacunarity, v["gain"], v["ridged"], v["wrap"]


def _octaves(shape, kind, scale, octaves, lacunarity, wrap, rng):
    """Build the octave evaluators; draws every random number up front."""
    h, w = shape
    gen = as_rng(rng)
    n_oct = 1 if kind == "white" else octaves
    out = []
    for k in range(n_oct):
        seed = int(gen.integers(0, 2**32))
        # With wrap the base count is rounded first, so integer lacunarities
        # give exact multiples (octave k of scale 2.6 has 3 * 2**k cells).
        cells = (max(1, round(scale)) if wrap else scale) * lacunarity**k
        # Random sub-lattice offsets stop the octaves' lattice points (where
        # Perlin is 0) from lining up; a translation keeps a periodic field periodic.
        offset = tuple(gen.uniform(0.0, 1024.0, size=2))
        if kind == "simplex":
            if wrap:
                n_x = max(1, round(cells))
                m = max(1, round(n_x * h / w / (2 * SQRT3_2)))
                period = (n_x, m)
                cx, cy = float(n_x), None
            else:
                period, cx, cy = None, cells, cells * h / w
        elif wrap:
            n_x = max(1, round(cells))
            n_y = max(1, round(n_x * h / w))
            period, cx, cy = (n_x, n_y), float(n_x), float(n_y)
        else:
            period, cx, cy = None, cells, cells * h / w
        out.append(_Octave(kind, shape, cx, cy, seed, offset, period))
    return out


def _combine(layers, weights, ridged):
    """fBm or ridged multifractal of signed layers, mapped to [0, 1].

    ``weights`` are the octave amplitudes: scalars, or arrays broadcasting
    against the layers (the texture's ``detail="octaves"`` mode uses per-row ones).
    """
    total = sum(weights)
    acc = np.zeros(layers[0].shape, dtype=np.float32)
    if not ridged:
        for a, s in zip(weights, layers, strict=True):
            acc += np.float32(a) * s if np.isscalar(a) else a * s
        acc *= np.float32(0.5) / total
        acc += np.float32(0.5)
        return acc
    # Musgrave's ridged multifractal: fold each octave to (1 - |s|)^2 and let
    # the previous octave's signal weight the next, so detail gathers on ridges.
    weight = np.ones_like(acc)
    for a, s in zip(weights, layers, strict=True):
        sig = np.float32(1) - np.abs(s)
        sig *= sig
        sig *= weight
        acc += np.float32(a) * sig if np.isscalar(a) else a * sig
        weight = np.clip(np.float32(2) * sig, 0.0, 1.0)
    acc /= total
    return acc


def _field(octs, t, weights, ridged):
    """:func:`_combine` of the octaves' layers at phase ``t``, the same values.

    Simplex octaves are combined block by block (:class:`SimplexBlocks`): each block's
    layers are made and summed while they are in the CPU cache, and no full-size layer
    is kept. Every value comes from the same operations in the same order.
    """
    if octs[0].kind != "simplex":
        return _combine([o.layer(t) for o in octs], weights, ridged)
    h, w = octs[0].shape
    blocks = SimplexBlocks(w)
    evals = [o.simplex_rows(t) for o in octs]
    out = np.empty((h, w), dtype=np.float32)
    for r0, r1 in blocks.ranges(h):
        buffers = blocks.buffers(r1 - r0)
        layers = [rows(r0, r1, buffers) for rows in evals]
        rows_weights = [a if np.isscalar(a) else a[r0:r1] for a in weights]
        out[r0:r1] = _combine(layers, rows_weights, ridged)
    return out


def _gains(n, gain):
    return [gain**k for k in range(n)]


@defaults_from(_FIELD_PARAMS)
def noise_field(
    shape,
    *,
    kind,
    scale,
    octaves,
    lacunarity,
    gain,
    ridged,
    wrap,
    rng=None,
) -> np.ndarray:
    """A 2D noise field, float32 in [0, 1].

    Parameters
    ----------
    shape : (int, int)
        ``(height, width)`` in pixels.
    kind : {"value", "gradient", "simplex", "worley", "white"}
        Lattice value noise, Perlin gradient noise, simplex noise on a
        triangular lattice, Worley F1 cellular distance, or per-pixel white
        noise (``white`` ignores ``scale``, ``octaves``, ``lacunarity``, ``gain``).
    scale : float
        Lattice cells across the width (> 0). The height gets cells in
        proportion to the aspect ratio. With ``wrap=True`` both counts are
        rounded to integers (at least 1) so the field tiles; simplex rounds
        its vertical period to a whole number of ``sqrt(3)``-high triangle
        row pairs, stretching its triangles by at most a few percent.
    octaves : int
        Number of fBm octaves (1 to 12); octave ``k`` has ``scale *
        lacunarity**k`` cells and weight ``gain**k``.
    lacunarity : float
        Frequency ratio between octaves (> 1). With ``wrap=True`` octave k
        has ``round(round(scale) * lacunarity**k)`` cells, so a non-integer
        lacunarity is approximated octave by octave (integers are exact).
    gain : float
        Amplitude ratio between octaves, in (0, 1].
    ridged : bool
        Ridged multifractal: each signed octave ``s`` is folded to
        ``(1 - |s|)**2`` and weighted by the previous octave (Musgrave).
    wrap : bool
        Tile along x and y (the last column continues into the first).
    rng : None, int or numpy.random.Generator
        Seed; the same seed gives the same bytes.

    Returns
    -------
    ndarray, shape (H, W), float32
        Values in [0, 1], normalised by the theoretical range of the kind
        (see the module docstring), not by the image's own min/max.

    Examples
    --------
    >>> f = noise_field((64, 128), kind="simplex", scale=6, octaves=3, rng=1)
    >>> f.shape, f.dtype, bool(0 <= f.min() and f.max() <= 1)
    ((64, 128), dtype('float32'), True)
    """
    shape, kind, scale, octaves, lacunarity, gain, ridged, wrap = _check_common(
        shape, kind, scale, octaves, lacunarity, gain, ridged, wrap
    )
    octs = _octaves(shape, kind, scale, octaves, lacunarity, wrap, rng)
    return _field(octs, 0.0, _gains(len(octs), gain), ridged)


@defaults_from(_FIELD_PARAMS)
def noise_frames(
    shape,
    frames,
    *,
    kind,
    scale,
    octaves,
    lacunarity,
    gain,
    ridged,
    wrap,
    rng=None,
) -> np.ndarray:
    """A seamlessly looping noise animation, ``(F, H, W)`` float32 in [0, 1].

    Every lattice attribute (gradient angle, lattice value, Worley feature
    point, white-noise phase) travels once or twice around a circle over the
    loop, with an integer winding drawn per lattice point from {-2, -1, 1, 2}.
    Frame ``f`` samples phase ``f / frames``, so the frame after the last is
    frame 0 again and the step from frame F-1 to frame 0 is an ordinary step.
    Frame 0 equals :func:`noise_field` with the same arguments and seed.
    Parameters are those of :func:`noise_field`; ``frames`` is an int >= 1.
    Motion per frame is about ``1 / frames`` of a turn, so more frames give
    slower, smoother motion.

    Examples
    --------
    >>> seq = noise_frames((32, 32), 8, kind="value", scale=4, rng=0)
    >>> seq.shape
    (8, 32, 32)
    >>> bool(np.array_equal(seq[0], noise_field((32, 32), kind="value", scale=4, rng=0)))
    True
    """
    frames = check_frames(frames)
    shape, kind, scale, octaves, lacunarity, gain, ridged, wrap = _check_common(
        shape, kind, scale, octaves, lacunarity, gain, ridged, wrap
    )
    octs = _octaves(shape, kind, scale, octaves, lacunarity, wrap, rng)
    weights = _gains(len(octs), gain)
    out = np.empty((frames, *shape), dtype=np.float32)
    for f in range(frames):
        out[f] = _field(octs, f / frames, weights, ridged)
    return out


# ----------------------------------------------------------------------------
# The tone texture
# ----------------------------------------------------------------------------

DETAIL_MODES = ("fade", "octaves", "none")

_TEXTURE_PARAMS = [
    _FIELD["kind"],
    replace(_FIELD["scale"], low=0.5, low_open=False, high=1024.0),
    replace(_FIELD["octaves"], default=4),
    replace(_FIELD["lacunarity"], low=1.1, low_open=False),
    replace(_FIELD["gain"], low=0.05, low_open=False),
    _FIELD["ridged"],
    _FIELD["wrap"],
    Param("contrast", "float", 1.0, "0 = plain tone ramp, 1 = full noise threshold", 0, 1),
    Param(
        "softness", "float", 0.3, "width of the soft threshold; 0 = hard two-tone", low=0, high=1
    ),
    Param(
        "tone_match",
        "float",
        0.5,
        "pull each column's mean luminance onto the plain ramp's: "
        "0 = only keep it rising (most natural noise), 1 = exactly the ramp's",
        low=0,
        high=1,
    ),
    Param(
        "detail",
        "choice",
        "fade",
        "how D shapes it: fade = noise fades to a flat ramp as D falls; "
        "octaves = fine octaves drop out as D falls; none = same in every row",
        choices=DETAIL_MODES,
    ),
    Param("dark", "color", (0.0, 0.0, 0.0), "colour where the texture is dark (unlit)"),
    Param("light", "color", (1.0, 1.0, 1.0), "colour where the texture is light (lit)"),
]


def _octave_weights(n, gain, detail, d_rows):
    """Octave amplitudes; for ``detail="octaves"`` per row (octave k fades in over
    D in [(k - 1) / (n - 1), k / (n - 1)])."""
    weights = _gains(n, gain)
    if detail != "octaves" or n == 1:
        return weights
    out = [weights[0]]
    for k in range(1, n):
        m = np.clip(d_rows * (n - 1) - (k - 1), 0.0, 1.0).astype(np.float32)
        out.append(np.float32(weights[k]) * m)
    return out


@register(
    "noise",
    params=_TEXTURE_PARAMS,
    summary="noise thresholded against the tone ramp; detail fades it (or its fine octaves)",
    category="noise",
)
def noise(
    shape,
    *,
    kind,
    scale,
    octaves,
    lacunarity,
    gain,
    ridged,
    wrap,
    contrast,
    softness,
    tone_match,
    detail,
    dark,
    light,
    rng=None,
    frames=None,
    progress=None,
):
    """Noise tone texture: tileable, animatable noise thresholded against x.

    The noise field (see :func:`noise_field`) is rank-equalised to a uniform
    ``u`` in (0, 1) over the whole texture (all frames when animated) and
    thresholded against the tone: a pixel is light where ``u`` exceeds a
    threshold that falls as x rises, with a soft step of width ``softness``.
    The grey value is ``v = (1 - a) * x + a * step`` (``a`` from ``contrast``
    and ``detail``), the colour ``dark + v * (light - dark)`` (sRGB), alpha 1.

    Tone guarantee: the threshold is set per column (and frame) so that the
    column's mean luminance never falls along x: column 0 is exactly
    ``dark``, the last column exactly ``light``, and in between the mean
    luminance is non-decreasing (strictly increasing when ``tone_match > 0``;
    equal to the plain dark-to-light ramp's when ``tone_match = 1``). This is
    exact for ``softness > 0``; a hard step (``softness = 0``) can only move
    whole pixels, so it holds to within one pixel per column. ``tone_match``
    trades natural noise (0: the field's own level sets, corrected only where a
    column would be darker than the one before it) against tone fidelity (1:
    each column matches the ramp, which can show faint vertical streaks where
    a big dark or light blob fills a column). Luminance is measured in linear
    light, so at x = 0.5 only about a fifth of a black/white texture is light
    (sRGB 0.5 is 21% luminance). If ``light`` is not brighter than ``dark`` in
    every step, the grey value ``v`` is matched instead of luminance.

    The detail axis D (row 0 = 1, last row = 0) acts through ``detail``:

    - ``"fade"``: ``a = contrast * D``, full noise at full detail fading to the
      flat tone ramp at the coarsest row (abstraction removes texture).
    - ``"octaves"``: ``a = contrast``; fBm octave k (k >= 1) fades out as D
      falls below k / (octaves - 1), so the coarsest row keeps only the base
      octave (abstraction removes fine detail, not the pattern).
    - ``"none"``: every row alike.

    Tiling: with ``wrap=True`` the noise field tiles along x and y. The
    texture cannot tile in value along x (it is a tone ramp) nor along y
    unless ``detail="none"`` (then rows, like the field, wrap seamlessly).

    Parameters
    ----------
    shape : (int, int)
        ``(height, width)`` of the texture.
    kind, scale, octaves, lacunarity, gain, ridged, wrap
        Noise field parameters, as in :func:`noise_field`.
    contrast : float
        Weight of the thresholded noise against the plain ramp, in [0, 1].
    softness : float
        Width of the threshold step in [0, 1]; 0 gives a hard two-tone texture.
    tone_match : float
        0 to 1: how closely each column's mean luminance follows the plain
        ramp (see above).
    detail : {"fade", "octaves", "none"}
        How the detail axis changes the texture (see above).
    dark, light : RGB tuple
        Colours of the dark and light ends.
    rng : None, int or numpy.random.Generator
        Seed; same seed, same bytes.
    frames : int or None
        If an int, return a seamlessly looping ``(frames, H, W, 4)`` sequence
        (see :func:`noise_frames`).
    progress : callable, optional
        ``progress(done, frames)`` after the noise field of each frame.

    Returns
    -------
    ndarray, (H, W, 4) or (F, H, W, 4) float32

    Examples
    --------
    >>> tex = noise((32, 64), kind="worley", scale=4, rng=2)
    >>> tex.shape, float(tex[:, 0, :3].max()), float(tex[:, -1, :3].min())
    ((32, 64, 4), 0.0, 1.0)
    """
    # Validate here too so direct calls get the same messages as generate().
    names = {p.name for p in _TEXTURE_PARAMS}
    v = check_values(_TEXTURE_PARAMS, {k: x for k, x in locals().items() if k in names})
    shape = check_shape(shape)
    if frames is not None:
        frames = check_frames(frames)
    shape, kind, scale, octaves, lacunarity, gain, ridged, wrap = _check_common(
        shape,
        v["kind"],
        v["scale"],
        v["octaves"],
        v["lacunarity"],
        v["gain"],
        v["ridged"],
        v["wrap"],
    )
    x, d = tone_detail_grid(shape)
    d_rows = d[:, :1]
    octs = _octaves(shape, kind, scale, octaves, lacunarity, wrap, rng)
    weights = _octave_weights(len(octs), gain, v["detail"], d_rows)
    times = [0.0] if frames is None else [f / frames for f in range(frames)]
    layers = []
    for t in times:
        layers.append(_field(octs, t, weights, ridged))
        if progress is not None:
            progress(len(layers), len(times))
    field = np.stack(layers)
    u = equalise(field)
    amount = np.float32(v["contrast"]) * (d_rows if v["detail"] == "fade" else np.float32(1))
    lut = luminance_lut(v["dark"], v["light"])
    tone = fit_tone(u, x[0], amount, v["softness"], lut, v["tone_match"])
    dark3 = np.asarray(v["dark"], dtype=np.float32)
    light3 = np.asarray(v["light"], dtype=np.float32)
    rgb = dark3 + tone[..., None] * (light3 - dark3)
    out = np.stack([assemble(frame, 1.0) for frame in rgb])
    return out[0] if frames is None else out
