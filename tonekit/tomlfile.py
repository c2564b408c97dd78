"""The one TOML loader of tonekit: every TOML file tonekit reads goes through it.

Presets (``render``/``shade``/``export --preset``, ``presets show``, the studio's
workspace presets), channel maps (``shade --passes FILE.toml``) and the gallery's scene
files are read with :mod:`tomllib` (data only, nothing is executed) through
:func:`loads` / :func:`load`, which add what :mod:`tomllib` lacks for files from
anywhere: a bound on nesting. ``tomllib`` parses arrays and inline tables recursively,
so a file nested a few hundred levels deep raised a ``RecursionError`` with a traceback
thousands of lines long, and a structure nested deeper than any tonekit file needs
(dotted keys parse without recursion) would reach the recursive validators after it.
Here both are refused, before and after parsing, as one error of the caller's type
that names the file.

Examples
--------
>>> loads('a = [1, [2, 3]]', where="x.toml")
{'a': [1, [2, 3]]}
>>> loads("a = " + "[" * 500 + "]" * 500, where="x.toml")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
tonekit.tomlfile.TomlError: x.toml: invalid TOML: nested 500 levels deep, more than ...
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

from tonekit.errors import TonekitError

__all__ = ["MAX_DEPTH", "TomlError", "load", "loads"]

#: Deepest nesting of tables and arrays a tonekit TOML file may have. The deepest
#: shipped files need 3 (``[[lights]]`` > a light > its ``direction`` array); tomllib
#: itself fails at a few hundred.
MAX_DEPTH = 32


class TomlError(TonekitError):
    """A TOML file cannot be read or parsed (the default error of :func:`loads`)."""


def _escaped(text: str, k: int) -> bool:
    """Whether the quote at ``text[k]`` follows an odd run of backslashes."""
    n = 0
    while k - n - 1 >= 0 and text[k - n - 1] == "\\":
        n += 1
    return n % 2 == 1


def bracket_depth(text: str) -> int:
    """The deepest nesting of ``[``/``{`` in TOML ``text``, outside strings and comments.

    A scan without recursion, so that a file :mod:`tomllib` would recurse through too
    deeply is refused before it is parsed. (It need not be exact: a file it
    under-counts still meets the ``RecursionError`` guard and the depth check of the
    parsed data.)

    >>> bracket_depth('a = [[1], {b = "[[[["}]  # [[[[')
    2
    """
    depth = best = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c in "\"'":
            triple = c * 3
            if text.startswith(triple, i):
                j = i + 3
                while True:
                    k = text.find(triple, j)
                    if k < 0:
                        return best  # unterminated: tomllib says where
                    if c == '"' and _escaped(text, k):
                        j = k + 1
                        continue
                    i = k + 3
                    while i < n and text[i] == c:  # up to two quotes end the content
                        i += 1
                    break
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if (c == '"' and text[j] == "\\") else 1
            i = j + 1
            continue
        if c in "[{":
            depth += 1
            best = max(best, depth)
        elif c in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return best


def data_depth(data: Any) -> int:
    """How many tables and arrays deep ``data`` nests below its top level (iteratively).

    >>> data_depth({"a": {"b": [1, [2]]}, "c": 1})
    3
    """
    best = 0
    stack = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            children = value.values()
        elif isinstance(value, list):
            children = value
        else:
            continue
        best = max(best, depth)
        stack.extend((child, depth + 1) for child in children)
    return best


def loads(text: str, *, where: str, error: type[Exception] = TomlError) -> dict[str, Any]:
    """Parse TOML ``text`` (from ``where``, named in errors); refuse it as ``error``.

    Raises ``error(f"{where}: invalid TOML: ...")`` for a syntax error and for nesting
    deeper than :data:`MAX_DEPTH` (checked on the text before parsing, and on the
    parsed data); ``error`` is the caller's (``PresetError``, ``PassesError``, ...).
    """
    depth = bracket_depth(text)
    if depth > MAX_DEPTH:
        raise error(f"{where}: invalid TOML: {_too_deep(depth)}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{where}: invalid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{where}: invalid TOML: {_too_deep(None)}") from None
    depth = data_depth(data)
    if depth > MAX_DEPTH:
        raise error(f"{where}: invalid TOML: {_too_deep(depth)}")
    return data


def _too_deep(depth: int | None) -> str:
    levels = "too many levels" if depth is None else f"{depth} levels"
    return f"nested {levels} deep, more than the {MAX_DEPTH} a tonekit file may have"


def read_text(path: str | os.PathLike, *, what: str, error: type[Exception] = TomlError) -> str:
    """The UTF-8 text of ``path``; a file that cannot be read is ``error`` naming it."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read {what}: {exc}") from None


def load(
    path: str | os.PathLike, *, what: str = "TOML file", error: type[Exception] = TomlError
) -> dict[str, Any]:
    """Read and parse the TOML file ``path`` (see :func:`loads`); ``what`` names the kind
    of file in a read error ("preset", "channel map")."""
    return loads(read_text(path, what=what, error=error), where=str(path), error=error)
