"""Procedural noise: tileable, loopable fields and noise tone textures.

Low-level arrays
    :func:`noise_field` — one ``(H, W)`` float32 field in [0, 1].
    :func:`noise_frames` — ``(F, H, W)``, looping seamlessly (frame F == frame 0).

Kinds: ``"value"``, ``"gradient"`` (Perlin), ``"simplex"`` (on a triangular
lattice so it can tile), ``"worley"`` (cellular, F1 distance) and ``"white"``.

Normalisation (deterministic, never per-image): every octave is divided by
the exact supremum of its kind, giving a signed layer in [-1, 1]; fBm sums
layers with weights ``gain**k`` and divides by the weight sum; the result is
mapped to [0, 1] by ``0.5 + 0.5 * s``. Fields therefore never clip and are
comparable across seeds and sizes, but a single gradient/simplex octave uses
the middle of the range (standard deviation about 0.1-0.2, see
:data:`TYPICAL_STD`); stretch it downstream if you need full contrast.
Worley's layer is ``2 * F1 / F1_max - 1`` (F1_max = 1.097 cells), so
``noise_field(kind="worley")`` is the F1 distance scaled to [0, 1].
"""

from __future__ import annotations

import numbers

import numpy as np

from ._noise_lattice import SQRT3_2, _Octave
from ._validate import ParameterError, as_rng, check_choice, check_frames, check_number, check_shape

KINDS = ("value", "gradient", "simplex", "worley", "white")

#: Rough standard deviation of a single-octave field of each kind (measured
#: on 1024^2 samples); documentation only, nothing depends on it.
TYPICAL_STD = {"value": 0.2, "gradient": 0.11, "simplex": 0.13, "worley": 0.11, "white": 0.29}

MAX_SCALE = 4096.0
MAX_OCTAVES = 12


def _check_bool(value, name):
    if not isinstance(value, bool | np.bool_):
        raise ParameterError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def _check_common(shape, kind, scale, octaves, lacunarity, gain, ridged, wrap):
    shape = check_shape(shape)
    kind = check_choice(kind, "kind", KINDS)
    scale = check_number(scale, "scale", low=0.0, high=MAX_SCALE, low_inclusive=False)
    if not isinstance(octaves, numbers.Integral) or isinstance(octaves, bool):
        raise ParameterError(f"octaves: expected an integer, got {octaves!r}")
    octaves = check_number(octaves, "octaves", low=1, high=MAX_OCTAVES, integer=True)
    lacunarity = check_number(lacunarity, "lacunarity", low=1.0, high=8.0, low_inclusive=False)
    gain = check_number(gain, "gain", low=0.0, high=1.0, low_inclusive=False)
    ridged = _check_bool(ridged, "ridged")
    wrap = _check_bool(wrap, "wrap")
    if scale * lacunarity ** (octaves - 1) > MAX_SCALE:
        raise ParameterError(
            f"octaves: scale {scale:g} * lacunarity {lacunarity:g}^{octaves - 1} exceeds "
            f"{MAX_SCALE:g} cells; use fewer octaves or a smaller scale"
        )
    return shape, kind, scale, octaves, lacunarity, gain, ridged, wrap


def _octaves(shape, kind, scale, octaves, lacunarity, wrap, rng):
    """Build the octave evaluators; draws every random number up front."""
    h, w = shape
    gen = as_rng(rng)
    n_oct = 1 if kind == "white" else octaves
    out = []
    for k in range(n_oct):
        seed = int(gen.integers(0, 2**32))
        cells = scale * lacunarity**k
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


def _combine(layers, gain, ridged):
    """fBm or ridged multifractal of signed layers, mapped to [0, 1]."""
    weights = [gain**k for k in range(len(layers))]
    total = np.float32(sum(weights))
    if not ridged:
        acc = np.zeros(layers[0].shape, dtype=np.float32)
        for a, s in zip(weights, layers, strict=True):
            acc += np.float32(a) * s
        acc *= np.float32(0.5) / total
        acc += np.float32(0.5)
        return acc
    # Musgrave's ridged multifractal: fold each octave to (1 - |s|)^2 and let
    # the previous octave's signal weight the next, so detail gathers on ridges.
    acc = np.zeros(layers[0].shape, dtype=np.float32)
    weight = np.ones_like(acc)
    for a, s in zip(weights, layers, strict=True):
        sig = np.float32(1) - np.abs(s)
        sig *= sig
        sig *= weight
        acc += np.float32(a) * sig
        weight = np.clip(np.float32(2) * sig, 0.0, 1.0)
    acc /= total
    return acc


def noise_field(
    shape,
    *,
    kind="gradient",
    scale=8.0,
    octaves=1,
    lacunarity=2.0,
    gain=0.5,
    ridged=False,
    wrap=True,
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
        Frequency ratio between octaves (> 1). With ``wrap=True`` every
        octave's cell count is rounded to an integer, so a non-integer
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
    return _combine([o.layer(0.0) for o in octs], gain, ridged)


def noise_frames(
    shape,
    frames,
    *,
    kind="gradient",
    scale=8.0,
    octaves=1,
    lacunarity=2.0,
    gain=0.5,
    ridged=False,
    wrap=True,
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
    out = np.empty((frames, *shape), dtype=np.float32)
    for f in range(frames):
        t = f / frames
        out[f] = _combine([o.layer(t) for o in octs], gain, ridged)
    return out
