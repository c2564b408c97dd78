"""A small declarative schema for TOML data: tables of :class:`Key`, checked with a path.

Used by preset files (:class:`~tonekit.presets.PresetError`), gallery scene files
(``SceneError``), channel maps and the render CLI. A :class:`Key` is tonekit's one
parameter descriptor (:class:`tonekit.core.params.Param`: the same kinds, checks, words
and "did you mean") written the way a schema table reads, ``{"name": Key(kind, default,
doc)}``. Validation walks the parsed TOML and the schema together and fails on the first
problem with a message that names the key by its table path (``look.params.z_min``),
echoes the value and says what was expected; an unknown key gets the closest valid one.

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

from collections.abc import Mapping
from typing import Any

from tonekit.core import params as _params
from tonekit.core.params import KINDS, REQUIRED, Param, closest, unknown

from .errors import TonekitError

__all__ = [
    "KINDS",
    "REQUIRED",
    "Key",
    "SchemaError",
    "check_table",
    "check_value",
    "closest",
    "shape_key",
    "unknown",
    "vector_key",
]

#: Largest side of a texture a data file may ask for, in pixels.
MAX_SIDE = 8192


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


class Key(Param):
    """One key of a schema table: a :class:`~tonekit.core.params.Param` whose name is its
    key in the table. ``Key(kind, default=REQUIRED, doc="", **options)``; ``keys`` (a
    ``table``'s or ``tables``' own keys) is a mapping name -> Key."""

    def __init__(self, kind: str, default: Any = REQUIRED, doc: str = "", *, name="", **options):
        Param.__init__(self, name, kind, default, doc, **options)

    @classmethod
    def like(cls, param: Param, **changes) -> Key:
        """The key of a table that holds ``param`` (``changes``: another default, doc...)."""
        fields = {
            f: getattr(param, f)
            for f in ("low", "high", "low_open", "choices", "alpha", "items", "auto", "keys")
        }
        fields.update(changes)
        kind = fields.pop("kind", param.kind)
        default = fields.pop("default", param.default)
        doc = fields.pop("doc", param.doc)
        return cls(kind, default, doc, **fields)


def shape_key(default, doc: str) -> Key:
    """A ``[height, width]`` key: two integers in [1, :data:`MAX_SIDE`]."""
    return Key("ints", default, doc, items=("height", "width"), low=1, high=MAX_SIDE)


def vector_key(default, doc: str = "") -> Key:
    """An ``[x, y, z]`` key: three finite numbers."""
    return Key("floats", default, doc, items=("x", "y", "z"))


def _raiser(where: str, error: type[SchemaError]):
    def make(path: str, reason: str) -> SchemaError:
        message = f"{where}: {path}: {reason}" if path else f"{where}: {reason}"
        return error(message, key=path or None, reason=reason)

    return make


def check_value(key: Key, value, where: str, path: str, *, error: type[SchemaError] = SchemaError):
    """Validate one value against its key; return it normalised (tuples, floats).

    Raises ``error`` (a :class:`SchemaError` subclass) naming ``where`` and ``path``.
    """
    return _guarded(where, error, lambda: key.check(value, where=path, error=_raiser(where, error)))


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
    prefix = f"{path}." if path else ""
    return _guarded(
        where,
        error,
        lambda: _params.check_table(keys, data, prefix=prefix, error=_raiser(where, error)),
    )


def _guarded(where: str, error: type[SchemaError], fn):
    try:
        return fn()
    except SchemaError as exc:
        if type(exc) is error:
            raise
        raise error(str(exc), key=exc.key, reason=exc.reason) from None
    except RecursionError:  # a pathologically nested file: still a user error, one line
        raise error(f"{where}: tables nested too deeply") from None
