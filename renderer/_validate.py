"""The renderer's errors for bad values, and its number validator for plain arguments.

Parameters of the Look and of the sources are :class:`tonekit.core.params.Param`
(tonekit's ground floor, which the renderer may import): their checks and the
"did you mean" (:func:`closest`, :func:`unknown`) are written there. Every message names
the field, echoes the value and says what was expected.
"""

from __future__ import annotations

import math

import numpy as np

from tonekit.core.params import ParamError, closest, unknown

from .errors import RendererError

__all__ = ["LookError", "check_number", "closest", "unknown"]


class LookError(RendererError, ParamError):
    """A bad Look field. ``field`` is its path (``alpha``, ``params.z_min``, ``outline.width``).

    ``str(error)`` is ``"<field>: <reason>"``; callers that know the field by another
    name (a preset key, a CLI option) use ``field`` and ``reason``. It is a
    :class:`tonekit.core.params.ParamError` too (its ``name`` is ``field``).
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        ParamError.__init__(self, field, reason)


def _fail(error: type[RendererError], where: str, reason: str):
    if issubclass(error, LookError):
        return error(where, reason)
    return error(f"{where}: {reason}")


def check_number(
    value,
    *,
    where: str,
    low=None,
    high=None,
    low_open=False,
    high_open=False,
    error: type[RendererError] = LookError,
) -> float:
    """A finite float in the range; raises ``error`` (:class:`LookError` by default)
    naming ``where``, echoing the value and saying what was expected."""
    if isinstance(value, bool | np.bool_):
        raise _fail(error, where, f"expected a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _fail(error, where, f"expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise _fail(error, where, f"expected a finite number, got {value!r}")
    bad_low = low is not None and (v <= low if low_open else v < low)
    bad_high = high is not None and (v >= high if high_open else v > high)
    if bad_low or bad_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        rng = f"{'(' if low_open else '['}{lo}, {hi}{')' if high_open else ']'}"
        raise _fail(error, where, f"expected a value in {rng}, got {v:g}")
    return v
