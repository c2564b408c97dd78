"""A small declarative schema for TOML data: keys, types, ranges and defaults.

The one schema engine and "did you mean" helper of tonekit, used by preset files
(:class:`~tonekit.presets.PresetError`), gallery scene files (``SceneError``) and the
render CLI. Validation walks the parsed TOML and the schema together and fails on the
first problem with a message that names the key by its table path
(``look.params.z_min``), echoes the value and says what was expected; an unknown key
gets the closest valid one.

Every function takes ``error``: the :class:`SchemaError` subclass to raise, so that a
preset problem is a ``PresetError`` and a scene problem a ``SceneError``.

Examples
--------
>>> keys = {"alpha": Key("choice", "opaque", "alpha mode", choices=("opaque", "front"))}
>>> check_table({"alpha": "front"}, keys, "look.toml")
{'alpha': 'front'}
>>> check_table({"alhpa": "front"}, keys, "look.toml")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
tonekit.schema.SchemaError: look.toml: alhpa: unknown key 'alhpa'; did you mean 'alpha'? ...
"""

from __future__ import annotations

import copy
import difflib
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .errors import TonekitError


class SchemaError(TonekitError):
    """A TOML data file holds a bad key or value (base of PresetError and SceneError).

    ``key`` is the key's table path (``look.params.z_min``) and ``reason`` the message
    without the file and key, when known: a caller that set the key from elsewhere (a
    CLI option) names that instead.
    """

    def __init__(self, message: str, *, key: str | None = None, reason: str | None = None):
        super().__init__(message)
        self.key = key
        self.reason = reason if reason is not None else message


def closest(name: str, valid: Iterable[str]) -> str | None:
    """The valid name closest to ``name``, or None when nothing is close.

    Compares against whole names and against their first ``_`` word, so that
    ``detial`` finds ``detail_source`` (difflib alone rates that pair too low).

    >>> closest("detial", ["detail_source", "x_source"])
    'detail_source'
    """
    valid = list(valid)
    best = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
    if best:
        return best[0]
    heads = {}
    for v in valid:
        heads.setdefault(v.split("_")[0], v)
    best = difflib.get_close_matches(name, list(heads), n=1, cutoff=0.6)
    if best:
        return heads[best[0]]
    best = difflib.get_close_matches(name, valid, n=1, cutoff=0.45)
    return best[0] if best else None


def unknown(what: str, name: str, valid: Iterable[str], *, owner: str = "") -> str:
    """``unknown key 'detial'; did you mean 'detail_source'? (valid: ...)``.

    ``owner`` follows the name: ``unknown parameter 'level' for generator 'cel'``.
    """
    valid = sorted(valid)
    msg = f"unknown {what} {name!r}" + (f" {owner}" if owner else "")
    near = closest(str(name), valid)
    if near is not None:
        msg += f"; did you mean {near!r}?"
    return msg + f" (valid: {', '.join(valid)})"


#: Marks a key without a default: it must be present.
REQUIRED = object()

KINDS = (
    "str",  # any string
    "bool",
    "int",
    "float",
    "choice",  # one of ``choices``
    "vec3",  # three finite numbers
    "color3",  # RGB in [0, 1]
    "color4",  # RGBA in [0, 1] (RGB accepted, alpha 1)
    "shape",  # [height, width], positive integers
    "pair",  # two finite numbers
    "table",  # a sub-table described by ``keys``
    "tables",  # an array of tables, each described by ``keys``
    "free",  # a table of arbitrary values, validated elsewhere (generator params)
)


@dataclass(frozen=True)
class Key:
    """One key of a schema table."""

    kind: str
    default: Any = REQUIRED
    doc: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    keys: Mapping[str, Key] = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown schema kind {self.kind!r}")


def _fail(where: str, path: str, msg: str):
    message = f"{where}: {path}: {msg}" if path else f"{where}: {msg}"
    raise SchemaError(message, key=path or None, reason=msg)


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _range(key: Key, value, where: str, path: str):
    if not math.isfinite(value):
        _fail(where, path, f"expected a finite number, got {value!r}")
    bad_low = key.low is not None and (value <= key.low if key.low_open else value < key.low)
    bad_high = key.high is not None and value > key.high
    if bad_low or bad_high:
        lo = "-inf" if key.low is None else f"{key.low:g}"
        hi = "inf" if key.high is None else f"{key.high:g}"
        lb = "(" if key.low_open else "["
        _fail(where, path, f"expected a value in {lb}{lo}, {hi}], got {value!r}")
    return value


def _numbers(value, n: int, where: str, path: str, what: str):
    if not isinstance(value, list) or len(value) != n or not all(map(_is_number, value)):
        _fail(where, path, f"expected {what} (a list of {n} numbers), got {value!r}")
    out = tuple(float(v) for v in value)
    if not all(map(math.isfinite, out)):
        _fail(where, path, f"expected finite numbers, got {value!r}")
    return out


def _check_value(key: Key, value, where: str, path: str):
    k = key.kind
    if k == "str":
        if not isinstance(value, str):
            _fail(where, path, f"expected a string, got {value!r}")
        return value
    if k == "bool":
        if not isinstance(value, bool):
            _fail(where, path, f"expected true or false, got {value!r}")
        return value
    if k == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            _fail(where, path, f"expected an integer, got {value!r}")
        return int(_range(key, value, where, path))
    if k == "float":
        if not _is_number(value):
            _fail(where, path, f"expected a number, got {value!r}")
        return float(_range(key, float(value), where, path))
    if k == "choice":
        if value not in key.choices:
            msg = (
                unknown("value", value, key.choices)
                if isinstance(value, str)
                else (f"expected one of {', '.join(map(repr, key.choices))}, got {value!r}")
            )
            _fail(where, path, msg)
        return value
    if k == "vec3":
        return _numbers(value, 3, where, path, "a vector [x, y, z]")
    if k == "pair":
        out = _numbers(value, 2, where, path, "a pair [a, b]")
        for v in out:
            _range(key, v, where, path)
        return out
    if k in ("color3", "color4"):
        n = 3 if k == "color3" else 4
        ok_len = isinstance(value, list) and len(value) in ((3,) if n == 3 else (3, 4))
        what = "[r, g, b]" if n == 3 else "[r, g, b] or [r, g, b, a]"
        if not ok_len or not all(map(_is_number, value)):
            _fail(where, path, f"expected a colour {what} in [0, 1], got {value!r}")
        out = tuple(float(v) for v in value) + ((1.0,) if len(value) < n else ())
        if not all(0.0 <= v <= 1.0 for v in out):
            _fail(where, path, f"expected colour values in [0, 1], got {value!r}")
        return out
    if k == "shape":
        ok = (
            isinstance(value, list)
            and len(value) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
        )
        if not ok or min(value) < 1 or max(value) > 8192:
            _fail(where, path, f"expected [height, width], integers in [1, 8192], got {value!r}")
        return (int(value[0]), int(value[1]))
    if k == "table":
        if not isinstance(value, dict):
            _fail(where, path, f"expected a table, got {value!r}")
        return _check_table(value, key.keys, where, path)
    if k == "tables":
        if isinstance(value, dict):
            value = [value]
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            _fail(where, path, f"expected an array of tables ([[{path}]]), got {value!r}")
        return tuple(_check_table(v, key.keys, where, f"{path}[{i}]") for i, v in enumerate(value))
    if k == "free":
        if not isinstance(value, dict):
            _fail(where, path, f"expected a table, got {value!r}")
        return dict(value)
    raise AssertionError(k)  # unreachable: kinds are checked in Key.__post_init__


def _check_table(data: Mapping, keys: Mapping[str, Key], where: str, path: str = "") -> dict:
    prefix = f"{path}." if path else ""
    for name in data:
        if name not in keys:
            _fail(where, f"{prefix}{name}", unknown("key", name, keys))
    out = {}
    for name, key in keys.items():
        if name in data:
            out[name] = _check_value(key, data[name], where, f"{prefix}{name}")
        elif key.default is REQUIRED:
            _fail(where, f"{prefix}{name}", "missing required key")
        elif key.kind in ("table", "tables") and key.default is None:
            out[name] = None
        elif key.kind == "table":
            out[name] = _check_table(dict(key.default), key.keys, where, f"{prefix}{name}")
        elif key.kind == "tables":  # a default array of tables gets its own defaults filled
            out[name] = _check_value(key, [dict(t) for t in key.default], where, f"{prefix}{name}")
        else:
            out[name] = copy.deepcopy(key.default)  # never share a mutable default
    return out


def check_value(key: Key, value, where: str, path: str, *, error: type[SchemaError] = SchemaError):
    """Validate one value against its key; return it normalised (tuples, floats).

    Raises ``error`` (a :class:`SchemaError` subclass) naming ``where`` and ``path``.
    """
    return _guarded(_check_value, error, where, key, value, where, path)


def check_table(
    data: Mapping,
    keys: Mapping[str, Key],
    where: str,
    path: str = "",
    *,
    error: type[SchemaError] = SchemaError,
) -> dict:
    """Validate a table; fill defaults; fail on unknown or missing keys.

    Raises ``error`` (a :class:`SchemaError` subclass) naming ``where`` and the key path.
    """
    return _guarded(_check_table, error, where, data, keys, where, path)


def _guarded(fn, error: type[SchemaError], where: str, *args):
    try:
        return fn(*args)
    except SchemaError as exc:
        if type(exc) is error:
            raise
        raise error(str(exc), key=exc.key, reason=exc.reason) from None
    except RecursionError:  # a pathologically nested file: still a user error, one line
        raise error(f"{where}: tables nested too deeply") from None
