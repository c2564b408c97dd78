"""The renderer's one number validator and one suggestion helper.

The renderer may not import tonekit (whose :mod:`tonekit.schema` does the same
for TOML files), so it keeps these small ones. Every message names the field,
echoes the value and says what was expected.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

import numpy as np

from .errors import RendererError


class LookError(RendererError):
    """A bad Look field. ``field`` is its path (``alpha``, ``params.z_min``, ``outline.width``).

    ``str(error)`` is ``"<field>: <reason>"``; callers that know the field by another
    name (a preset key, a CLI option) use ``field`` and ``reason``.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


def closest(name: str, valid: Iterable[str]) -> str | None:
    """The valid name closest to ``name`` (whole names, then their first ``_`` word)."""
    valid = [str(v) for v in valid]
    best = difflib.get_close_matches(str(name), valid, n=1, cutoff=0.6)
    if best:
        return best[0]
    heads: dict[str, str] = {}
    for v in valid:
        heads.setdefault(v.split("_")[0], v)
    best = difflib.get_close_matches(str(name), list(heads), n=1, cutoff=0.6)
    return heads[best[0]] if best else None


def unknown(what: str, name, valid: Iterable[str], *, owner: str = "") -> str:
    """``unknown key 'detial'; did you mean 'detail_source'? (valid: ...)``."""
    valid = [str(v) for v in valid]
    msg = f"unknown {what} {name!r}" + (f" {owner}" if owner else "")
    near = closest(name, valid) if isinstance(name, str) else None
    if near is not None:
        msg += f"; did you mean {near!r}?"
    return msg + f" (valid: {', '.join(valid) or 'none'})"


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


def check_choice(value, choices, *, where: str):
    """``value`` if it is one of ``choices``, else a :class:`LookError` with a suggestion."""
    try:
        index = list(choices).index(value)
    except ValueError:
        index = -1
    if isinstance(value, bool | np.bool_) and not isinstance(choices[index], bool):
        index = -1  # True == 1: a flag is not a sample count
    if index < 0:
        shown = ["none" if c is None else str(c) for c in choices]
        if isinstance(value, str):
            raise LookError(where, unknown("value", value, shown))
        raise LookError(where, f"expected one of {', '.join(shown)}, got {value!r}")
    return choices[index]  # the table's own value (4, not numpy.int64(4))


def check_bool(value, *, where: str) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise LookError(where, f"expected true or false, got {value!r}")
    return bool(value)


def check_color(value, *, where: str, sizes=(3,)) -> tuple[float, ...]:
    """A colour of ``sizes`` components in [0, 1] as a tuple of floats."""
    what = " or ".join(f"{n} numbers" for n in sizes)
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise LookError(where, f"expected a colour of {what} in [0, 1], got {value!r}") from None
    if isinstance(value, str) or arr.size not in sizes or not np.isfinite(arr).all():
        raise LookError(where, f"expected a colour of {what} in [0, 1], got {value!r}")
    if arr.min() < 0.0 or arr.max() > 1.0:
        raise LookError(where, f"expected colour values in [0, 1], got {value!r}")
    return tuple(float(c) for c in arr)
