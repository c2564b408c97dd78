"""One parameter descriptor for all of tonekit: name, kind, default, range, doc.

A generator's parameters (:mod:`tonekit.generators`), a tone or detail source's
(:mod:`tonekit.renderer.sources`), a Look field (:class:`tonekit.renderer.look.Field`
extends :class:`Param`) and a key of a TOML schema (:class:`tonekit.schema.Key` extends
it) are all a :class:`Param`. The rules that a value must follow, the words that
describe it, its JSON form and the "did you mean" for a misspelt name are written here
once and serve the Python API, preset and scene files, the command line and the studio.

The kinds (:data:`KINDS`, one vocabulary):

============  ============================================================================
``bool``      true or false
``int``       an integer (a float with no fraction is taken: ``3.0`` is 3)
``float``     a finite number
``str``       a string
``choice``    one of ``choices`` (``None`` among them is written ``"none"`` in data)
``color``     sRGB ``[r, g, b]`` in [0, 1] or ``"#rrggbb"``; with ``alpha``, RGBA too
              (``[r, g, b]`` gets alpha 1)
``floats``    a list of numbers; ``items`` names a fixed list (``("x", "y", "z")``)
``ints``      a list of integers; ``items`` as for ``floats`` (``("height", "width")``)
``table``     a table of its own parameters (``keys``)
``tables``    an array of such tables
``free``      a table whose values another table checks (a generator's parameters)
============  ============================================================================

``low``/``high`` bound numbers and every item of a list (``low_open``: ``low`` itself is
out). A default of ``None`` means absent or automatic (``auto`` says from what; such a
parameter also takes ``"auto"`` in data); :data:`REQUIRED` means there is no default.

Every check raises ``error(name, reason)``: :class:`ParamError` unless the caller gives
its own (the generators' ``ParameterError``, the renderer's ``LookError``, the studio's
HTTP refusal), so that one rule gives each layer its own error type.

This module imports the standard library only: importing it costs nothing.

Examples
--------
>>> width = Param("width", "float", 1.5, "stroke width in pixels", low=0.25, high=32.0)
>>> width.check(2)
2.0
>>> width.parse("40")
Traceback (most recent call last):
...
tonekit.core.params.ParamError: width: expected a value in [0.25, 32], got 40.0
>>> width.describe()
'stroke width in pixels (a number in [0.25, 32]; default 1.5)'
>>> unknown("parameter", "widht", ["width", "length"])
"unknown parameter 'widht'; did you mean 'width'? (valid: width, length)"
"""

from __future__ import annotations

import copy
import difflib
import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

#: The kinds of value a parameter may hold, and what each is in words.
KINDS: dict[str, str] = {
    "bool": "true or false",
    "int": "an integer",
    "float": "a number",
    "str": "a string",
    "choice": "one of its choices",
    "color": "an sRGB colour in [0, 1]",
    "floats": "a list of numbers",
    "ints": "a list of integers",
    "table": "a table of its own keys",
    "tables": "an array of tables of its own keys",
    "free": "a table of parameters checked by its owner",
}
#: The kinds that hold tables of other values.
TABLE_KINDS = frozenset({"table", "tables", "free"})


class ParamError(ValueError):
    """A value a parameter refuses. ``str(error)`` is ``"name: reason"``.

    ``name`` is the parameter's path (``width``, ``params.z_min``, ``stops[1]``) and
    ``reason`` the message without it. Built from one message (``ParamError("...")``),
    ``name`` is None and ``reason`` the message.
    """

    def __init__(self, name: str, reason: str | None = None):
        if reason is None:
            self.name, self.reason = None, name
            super().__init__(name)
        else:
            self.name, self.reason = name, reason
            super().__init__(f"{name}: {reason}")

    def __reduce__(self):  # pickles with its parts (worker processes send it back)
        args = (self.reason,) if self.name is None else (self.name, self.reason)
        return type(self), args, self.__dict__


#: ``error(name, reason) -> Exception``: how a check reports a refused value.
ErrorFactory = Callable[[str, str], Exception]


class _Required:
    """The marker of a parameter without a default (it must be given)."""

    def __repr__(self) -> str:
        return "REQUIRED"

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):
        return "REQUIRED"


#: Marks a parameter without a default: it must be given.
REQUIRED = _Required()


# ------------------------------------------------------------------ did you mean
def closest(name: str, valid: Iterable) -> str | None:
    """The valid name closest to ``name``, or None when nothing is close.

    Compares against whole names and against their first ``_`` word, so that
    ``detial`` finds ``detail_source`` (difflib alone rates that pair too low).

    >>> closest("detial", ["detail_source", "x_source"])
    'detail_source'
    """
    valid = [str(v) for v in valid]
    name = str(name)
    best = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
    if best:
        return best[0]
    heads: dict[str, str] = {}
    for v in valid:
        heads.setdefault(v.split("_")[0], v)
    best = difflib.get_close_matches(name, list(heads), n=1, cutoff=0.6)
    if best:
        return heads[best[0]]
    best = difflib.get_close_matches(name, valid, n=1, cutoff=0.45)
    return best[0] if best else None


def unknown(
    what: str, name, valid: Iterable, *, owner: str = "", prefix: str = "", listed: bool = True
) -> str:
    """``unknown key 'detial'; did you mean 'detail_source'? (valid: ...)``.

    ``valid`` is listed in the order given; ``owner`` follows the name
    (``unknown parameter 'level' for generator 'cel'``). ``prefix`` is written before every
    valid name and is not compared (``builtin:`` of a model); without ``listed`` the
    valid names are not listed (a command's options: ``--help`` lists them).

    >>> unknown("model", "builtin:spto", ["spot", "ant"], prefix="builtin:")
    "unknown model 'builtin:spto'; did you mean 'builtin:spot'? (valid: builtin:spot, builtin:ant)"
    """
    valid = [str(v) for v in valid]
    msg = f"unknown {what} {name!r}" + (f" {owner}" if owner else "")
    bare = name.removeprefix(prefix) if isinstance(name, str) else None
    near = closest(bare, valid) if bare is not None else None
    if near is not None:
        msg += f"; did you mean {prefix + near!r}?"
    if not listed:
        return msg
    return msg + f" (valid: {', '.join(prefix + v for v in valid) or 'none'})"


# --------------------------------------------------------------- value checks
class _Refused(Exception):
    """A value check failed: ``reason``, at ``sub`` below the parameter (``[1]``)."""

    def __init__(self, reason: str, sub: str = ""):
        self.reason, self.sub = reason, sub


def _plain(value):
    """NumPy scalars and arrays as Python values (this module does not import NumPy)."""
    if value is None or isinstance(value, str | bool | int | float):
        return value
    if hasattr(value, "dtype") and callable(getattr(value, "tolist", None)):
        return value.tolist()
    return value


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_integral(v) -> bool:
    if isinstance(v, numbers.Integral):
        return True
    return isinstance(v, float) and math.isfinite(v) and v.is_integer()


def _text(value) -> str:
    """A value as users write it (TOML/JSON-like): ``true``, ``none``, ``[1, 0.5]``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


def data_form(value):
    """A value in JSON form: tuples as lists (None stays None)."""
    if isinstance(value, tuple | list):
        return [data_form(v) for v in value]
    if isinstance(value, Mapping):
        return {k: data_form(v) for k, v in value.items()}
    if value is REQUIRED:
        return None
    return value


_TRUE, _FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


@dataclass(frozen=True)
class Param:
    """One parameter: its name, kind (:data:`KINDS`), default, one-line doc and range.

    Parameters
    ----------
    name : the name users write.
    kind : one of :data:`KINDS`.
    default : the value when none is given (normalised by :meth:`check`); None: absent or
        automatic; :data:`REQUIRED`: it must be given.
    doc : one line: what it is.
    low, high, low_open : the range of a number (and of every item of a list).
    choices : the values of a ``choice``.
    alpha : a ``color`` takes RGBA too (RGB gets alpha 1).
    items : the names of a fixed list's items (``floats``, ``ints``).
    auto : a default None is automatic: from what (and ``"auto"`` is a value).
    keys : the parameters of a ``table`` (or of each of its ``tables``), by name.
    """

    name: str
    kind: str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple = ()
    alpha: bool = False
    items: tuple[str, ...] = ()
    auto: str = ""
    keys: Mapping[str, Param] = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            kinds = ", ".join(KINDS)
            raise ValueError(f"Param {self.name!r}: unknown kind {self.kind!r} (kinds: {kinds})")
        if self.kind == "choice" and not self.choices:
            raise ValueError(f"Param {self.name!r}: a choice needs choices")
        if self.items and self.kind not in ("floats", "ints"):
            raise ValueError(f"Param {self.name!r}: items name the entries of a list kind")
        if self.alpha and self.kind != "color":
            raise ValueError(f"Param {self.name!r}: alpha is for colours")
        object.__setattr__(self, "choices", tuple(self.choices))
        if self.kind not in TABLE_KINDS and self.default not in (None, REQUIRED):
            # The table's own default must pass its own rule (a typo fails at import).
            object.__setattr__(self, "default", self.check(self.default, error=_bad_default))

    # -------------------------------------------------------------- checking
    def check(self, value, *, where: str | None = None, error: ErrorFactory = ParamError):
        """``value`` checked and normalised (floats, ints, tuples for colours and lists).

        Raises ``error(where, reason)`` (``where`` defaults to the name); the reason names
        what was expected and echoes the value.
        """
        where = self.name if where is None else where
        value = _plain(value)
        if self.default is None and (value is None or (self.auto and value == "auto")):
            return None  # absent, or automatic
        if self.kind in TABLE_KINDS:
            return self._check_table(value, where, error)
        try:
            return _CHECKS[self.kind](self, value)
        except _Refused as refused:
            raise error(where + refused.sub, refused.reason) from None

    def parse(self, text: str, *, where: str | None = None, error: ErrorFactory = ParamError):
        """The value of a command-line string (``--set name=TEXT``), checked.

        Numbers as Python writes them, booleans as ``true/false``, ``yes/no``, ``on/off``
        or ``1/0``, lists and colours comma-separated (``0.2,0.4,1``; a colour also
        ``#rrggbb``, and ``transparent`` when it takes alpha), ``none`` and ``auto``
        where they are values.
        """
        where = self.name if where is None else where
        t = str(text).strip()
        k = self.kind
        try:
            if self.default is None and self.auto and t.lower() == "auto":
                value = None
            elif k == "float":
                value = float(t)
            elif k == "int":
                value = float(t) if "." in t or "e" in t.lower() else int(t)
            elif k == "bool":
                if t.lower() not in _TRUE + _FALSE:
                    raise ValueError(t)
                value = t.lower() in _TRUE
            elif k in ("floats", "ints"):
                value = [float(s) for s in t.split(",") if s.strip()]
            elif k == "color":
                value = _color_text(t, self.alpha)
            elif k == "choice":
                names = dict(zip(self.choice_names, self.choices, strict=True))
                value = names.get(t, t)
            elif k == "str":
                value = t
            else:
                raise error(where, f"{k} parameters are not set from text")
        except ValueError:
            raise error(where, f"expected {self.noun()}, got {text!r}") from None
        return self.check(value, where=where, error=error)

    def _check_table(self, value, where: str, error: ErrorFactory):
        if self.kind == "tables":
            if isinstance(value, Mapping):
                value = [value]
            if not isinstance(value, list | tuple) or not all(
                isinstance(v, Mapping) for v in value
            ):
                raise error(where, f"expected an array of tables ([[{where}]]), got {value!r}")
            return tuple(
                check_table(self.keys, v, prefix=f"{where}[{i}].", error=error)
                for i, v in enumerate(value)
            )
        if not isinstance(value, Mapping):
            raise error(where, f"expected a table, got {value!r}")
        if self.kind == "free":
            return dict(value)
        return check_table(self.keys, value, prefix=f"{where}.", error=error)

    def default_value(self, *, where: str | None = None, error: ErrorFactory = ParamError):
        """The value of an absent parameter: a copy of the default (a table's filled in)."""
        if self.default is REQUIRED:
            raise error(self.name if where is None else where, "missing required key")
        if self.kind in ("table", "tables") and self.default is not None:
            return self.check(copy.deepcopy(self.default), where=where, error=error)
        return copy.deepcopy(self.default)  # never share a mutable default

    # ------------------------------------------------------------ describing
    @property
    def choice_names(self) -> tuple[str, ...]:
        """``choices`` as users write them (``None`` -> ``"none"``, numbers as text)."""
        return tuple("none" if c is None else str(c) for c in self.choices)

    @property
    def bounded(self) -> bool:
        return self.low is not None or self.high is not None

    def interval(self) -> str:
        """The range as an interval: ``[0.25, 32]``, ``(0, inf]``."""
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"{'(' if self.low_open else '['}{lo}, {hi}]"

    def noun(self) -> str:
        """What the value is, without its range: ``a number``, ``[x, y, z] (3 numbers)``."""
        k = self.kind
        if k == "color":
            form = "[r, g, b] or [r, g, b, a]" if self.alpha else "[r, g, b]"
            return f"a colour {form} in [0, 1]"
        if k in ("floats", "ints"):
            what = "numbers" if k == "floats" else "integers"
            if self.items:
                return f"[{', '.join(self.items)}] (a list of {len(self.items)} {what})"
            return f"a list of {what}"
        if k == "choice":
            return "one of " + ", ".join(self.choice_names)
        return KINDS[k]

    def expected(self) -> str:
        """What the parameter takes, in words: ``a number in (0, 16]``, ``one of a, b``."""
        if self.kind in ("int", "float") and self.bounded:
            return f"{self.noun()} in {self.interval()}"
        if self.kind in ("floats", "ints") and self.bounded:
            return f"{self.noun()}, each in {self.interval()}"
        return self.noun()

    def describe_range(self) -> str:
        """The range in short, for help tables: ``[0.25, 32]``, ``a|b``, colour forms."""
        if self.kind == "choice":
            return "|".join(self.choice_names)
        if self.kind == "color":
            return "#rrggbb[aa] or r,g,b[,a]" if self.alpha else "#rrggbb or r,g,b"
        if self.kind in ("int", "float", "floats", "ints") and self.bounded:
            return self.interval()
        return ""

    def default_text(self) -> str:
        """The default as users write it (``automatic: ...`` for an automatic one)."""
        if self.default is None and self.auto:
            return f"automatic: {self.auto}"
        if self.default is REQUIRED:
            return "required"
        return _text(self.default)

    def describe(self) -> str:
        """One line for help texts: ``doc (what it takes; default ...)``."""
        return f"{self.doc} ({self.expected()}; default {self.default_text()})"

    @property
    def annotation(self):
        """The Python type of the checked value (for signatures): ``float | None``,
        ``Literal['phong', 'blinn']``, ``tuple[float, float, float]``."""
        k = self.kind
        if k == "choice":
            hint = Literal[self.choices]
        elif k == "color":
            rgb = tuple[float, float, float]
            hint = rgb | tuple[float, float, float, float] if self.alpha else rgb
        elif k in ("floats", "ints"):
            item = float if k == "floats" else int
            hint = tuple[(item,) * len(self.items)] if self.items else tuple[item, ...]
        elif k == "tables":
            hint = tuple[Mapping[str, Any], ...]
        elif k in ("table", "free"):
            hint = Mapping[str, Any]
        else:
            hint = {"bool": bool, "int": int, "float": float, "str": str}[k]
        return hint | None if self.default is None and None not in self.choices else hint

    def to_json(self) -> dict:
        """The parameter as JSON (``/api/generators``, ``/api/look/fields``, ``--json``)."""
        out = {
            "name": self.name,
            "kind": self.kind,
            "default": data_form(self.default),
            "required": self.default is REQUIRED,
            "doc": self.doc,
            "describe": self.describe(),
            "expected": self.expected(),
            "range": self.describe_range(),
            "low": self.low,
            "high": self.high,
            "low_open": self.low_open,
            "choices": [data_form(c) for c in self.choices] or None,
            "choice_names": list(self.choice_names) or None,
            "alpha": self.alpha,
            "items": list(self.items) or None,
            "auto": self.auto or None,
        }
        if self.keys:
            out["keys"] = [dict(p.to_json(), name=n) for n, p in self.keys.items()]
        return out


def _bad_default(name: str, reason: str) -> Exception:
    return ValueError(f"Param {name!r}: its default is not valid: {reason}")


def _number(p: Param, v, *, integer: bool):
    if not _is_number(v) or (integer and not _is_integral(v) and math.isfinite(v)):
        raise _Refused(f"expected {'an integer' if integer else 'a number'}, got {v!r}")
    if not math.isfinite(v):
        raise _Refused(f"expected a finite number, got {v!r}")
    low_ok = p.low is None or (v > p.low if p.low_open else v >= p.low)
    if not low_ok or (p.high is not None and v > p.high):
        raise _Refused(f"expected a value in {p.interval()}, got {v!r}")
    return int(v) if integer else float(v)


def _bool(p: Param, v):
    if not isinstance(v, bool):
        raise _Refused(f"expected true or false, got {v!r}")
    return v


def _str(p: Param, v):
    if not isinstance(v, str):
        raise _Refused(f"expected a string, got {v!r}")
    return v


def _choice(p: Param, v):
    if v == "none" and None in p.choices:
        return None
    for c in p.choices:
        # The table's own value (4, not 4.0); True == 1, but a flag is not a sample count.
        if c == v and isinstance(c, bool) == isinstance(v, bool):
            return c
    if isinstance(v, str):
        raise _Refused(unknown("value", v, p.choice_names))
    raise _Refused(f"expected one of {', '.join(p.choice_names)}, got {v!r}")


def _hex(text: str, alpha: bool) -> list[float] | None:
    s = text.strip().lower()
    digits = s[1:]
    if not s.startswith("#") or len(digits) not in ((6, 8) if alpha else (6,)):
        return None
    if not all(c in "0123456789abcdef" for c in digits):
        return None
    return [int(digits[i : i + 2], 16) / 255.0 for i in range(0, len(digits), 2)]


def _color_text(t: str, alpha: bool):
    if t.startswith("#"):
        return t  # the check reads '#rrggbb[aa]'
    if alpha and t.lower() == "transparent":
        return [1.0, 1.0, 1.0, 0.0]
    return [float(s) for s in t.split(",")]


def _color(p: Param, v):
    expected = f"expected {p.noun()} or '#rrggbb{'[aa]' if p.alpha else ''}', got {v!r}"
    if isinstance(v, str):
        vals = _hex(v, p.alpha)
        if vals is None:
            raise _Refused(expected)
    elif isinstance(v, list | tuple) and all(_is_number(_plain(c)) for c in v):
        vals = [float(_plain(c)) for c in v]
    else:
        raise _Refused(expected)
    if len(vals) not in ((3, 4) if p.alpha else (3,)):
        raise _Refused(expected)
    if not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in vals):
        raise _Refused(f"expected colour values in [0, 1], got {v!r}")
    return tuple(vals) + ((1.0,) if p.alpha and len(vals) == 3 else ())


def _list(p: Param, v, *, integer: bool):
    ok = isinstance(v, list | tuple) and (len(v) == len(p.items) if p.items else len(v) > 0)
    if not ok:
        raise _Refused(f"expected {p.noun()}, got {v!r}")
    out = []
    for i, item in enumerate(v):
        try:
            out.append(_number(p, _plain(item), integer=integer))
        except _Refused as refused:
            raise _Refused(refused.reason, f"[{i}]") from None
    return tuple(out)


_CHECKS: dict[str, Callable] = {
    "bool": _bool,
    "int": lambda p, v: _number(p, v, integer=True),
    "float": lambda p, v: _number(p, v, integer=False),
    "str": _str,
    "choice": _choice,
    "color": _color,
    "floats": lambda p, v: _list(p, v, integer=False),
    "ints": lambda p, v: _list(p, v, integer=True),
}


# ------------------------------------------------------------------- tables
def by_name(params: Iterable[Param] | Mapping[str, Param]) -> dict[str, Param]:
    """``{name: Param}`` of a sequence of parameters (a mapping is taken as it is)."""
    if isinstance(params, Mapping):
        return dict(params)
    return {p.name: p for p in params}


def find(
    params,
    name: str,
    *,
    what: str = "parameter",
    owner: str = "",
    error: ErrorFactory = ParamError,
) -> Param:
    """The parameter ``name`` of ``params``; an unknown name is refused with the closest."""
    table = by_name(params)
    try:
        return table[name]
    except (KeyError, TypeError):
        raise error(str(name), unknown(what, name, table, owner=owner)) from None


def defaults(params) -> dict[str, Any]:
    """``{name: default}`` of ``params``."""
    return {n: p.default for n, p in by_name(params).items()}


def check_table(
    params,
    values: Mapping,
    *,
    prefix: str = "",
    what: str = "key",
    owner: str = "",
    error: ErrorFactory = ParamError,
    fill: bool = True,
) -> dict[str, Any]:
    """``values`` checked against ``params`` (a sequence of Param, or a mapping by name).

    An unknown name is refused first, with the closest valid one; every given value is
    checked; with ``fill`` an absent one takes its default (a :data:`REQUIRED` one is
    refused). Errors name ``prefix + name``.
    """
    table = by_name(params)
    if not isinstance(values, Mapping):
        raise error(prefix.rstrip(".") or "table", f"expected a table, got {values!r}")
    for key in values:
        if key not in table:
            raise error(f"{prefix}{key}", unknown(what, key, table, owner=owner))
    out: dict[str, Any] = {}
    for name, p in table.items():
        path = f"{prefix}{name}"
        if name in values:
            out[name] = p.check(values[name], where=path, error=error)
        elif fill:
            out[name] = p.default_value(where=path, error=error)
    return out
