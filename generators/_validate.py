"""Argument validation shared by every generator.

Messages follow one pattern so users can act on them: they name the
parameter, echo the value they got and say what was expected.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

from tonekit.core.params import ParamError

#: Largest texture a generator will make, in pixels per frame. Tone textures
#: are small (a few hundred pixels a side); this only stops typos like 40960.
MAX_PIXELS = 64 * 1024 * 1024


class ParameterError(ParamError):
    """A generator parameter is out of its documented type or range.

    A :class:`tonekit.core.params.ParamError`: ``name`` is the parameter (when known) and
    ``reason`` what is wrong with its value.
    """


def as_rng(rng) -> np.random.Generator:
    """Normalise ``rng`` (None, int seed or Generator) to a ``numpy.random.Generator``."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, numbers.Integral) and not isinstance(rng, bool)):
        if rng is not None and rng < 0:
            raise ParameterError(f"rng: expected a non-negative seed, got {rng!r}")
        return np.random.default_rng(rng)
    raise ParameterError(
        f"rng: expected None, a non-negative int seed or numpy.random.Generator, got {rng!r}"
    )


def check_shape(shape, *, name: str = "shape", min_size: int = 1) -> tuple[int, int]:
    """Validate a ``(H, W)`` texture shape and return it as a tuple of ints."""
    if not isinstance(shape, Sequence) or isinstance(shape, str) or len(shape) != 2:
        raise ParameterError(f"{name}: expected a (height, width) pair, got {shape!r}")
    out = []
    for v in shape:
        if not isinstance(v, numbers.Integral) or isinstance(v, bool):
            raise ParameterError(f"{name}: expected integer sizes, got {shape!r}")
        if v < min_size:
            raise ParameterError(f"{name}: each size must be >= {min_size}, got {shape!r}")
        out.append(int(v))
    h, w = out
    if h * w > MAX_PIXELS:
        raise ParameterError(
            f"{name}: {w}x{h} is {h * w} pixels, over the limit of {MAX_PIXELS} pixels"
        )
    return h, w


def check_frames(frames, *, name: str = "frames") -> int:
    """Validate a frame count (>= 1)."""
    if not isinstance(frames, numbers.Integral) or isinstance(frames, bool) or frames < 1:
        raise ParameterError(f"{name}: expected an integer >= 1, got {frames!r}")
    return int(frames)


def check_number(
    value,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    integer: bool = False,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
):
    """Check a scalar lies in a range; return it as float (or int)."""
    ok_type = numbers.Integral if integer else numbers.Real
    if not isinstance(value, ok_type) or isinstance(value, bool):
        kind = "an integer" if integer else "a number"
        raise ParameterError(f"{name}: expected {kind}, got {value!r}")
    if not np.isfinite(value):
        raise ParameterError(f"{name}: expected a finite number, got {value!r}")
    bad_low = low is not None and (value < low if low_inclusive else value <= low)
    bad_high = high is not None and (value > high if high_inclusive else value >= high)
    if bad_low or bad_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "[" if low_inclusive else "("
        hb = "]" if high_inclusive else ")"
        raise ParameterError(f"{name}: expected a value in {lb}{lo}, {hi}{hb}, got {value!r}")
    return int(value) if integer else float(value)


def check_choice(value, name: str, choices: Sequence[str]) -> str:
    """Check ``value`` is one of ``choices``."""
    if value not in choices:
        raise ParameterError(
            f"{name}: expected one of {', '.join(map(repr, choices))}, got {value!r}"
        )
    return value


def check_color(value, name: str, *, alpha: bool = False) -> tuple[float, ...]:
    """Parse an RGB(A) colour: a sequence of floats in [0, 1] or a '#rrggbb[aa]' string."""
    n = 4 if alpha else 3
    if isinstance(value, str):
        s = value.strip().lstrip("#")
        if len(s) in (6, 8) and all(c in "0123456789abcdefABCDEF" for c in s):
            vals = [int(s[i : i + 2], 16) / 255.0 for i in range(0, len(s), 2)]
        else:
            parts = [p for p in value.split(",") if p.strip()]
            try:
                vals = [float(p) for p in parts]
            except ValueError:
                raise ParameterError(
                    f"{name}: expected '#rrggbb' or comma-separated floats, got {value!r}"
                ) from None
    elif isinstance(value, Sequence | np.ndarray):
        vals = [float(v) for v in value]
    else:
        raise ParameterError(f"{name}: expected a colour, got {value!r}")
    if len(vals) == 3 and alpha:
        vals.append(1.0)
    if len(vals) != n or not all(np.isfinite(vals)) or min(vals) < 0 or max(vals) > 1:
        what = "RGBA" if alpha else "RGB"
        raise ParameterError(f"{name}: expected {what} values in [0, 1], got {value!r}")
    return tuple(vals)


def check_texture(texture, name: str = "texture") -> np.ndarray:
    """Check an ``(H, W, 4)`` float tone texture (or ``(F, H, W, 4)`` sequence)."""
    arr = np.asarray(texture)
    if arr.ndim not in (3, 4) or arr.shape[-1] != 4 or 0 in arr.shape:
        raise ParameterError(
            f"{name}: expected an (H, W, 4) or (F, H, W, 4) array, got shape {arr.shape}"
        )
    if not np.issubdtype(arr.dtype, np.floating):
        raise ParameterError(f"{name}: expected a float array, got dtype {arr.dtype}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: contains NaN or infinite values")
    return arr.astype(np.float32, copy=False)
