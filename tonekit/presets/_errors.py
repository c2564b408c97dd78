"""The error a bad preset (or gallery scene) file raises."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from tonekit.errors import TonekitError


class PresetError(TonekitError):
    """A preset file is missing, is not valid TOML, or holds a bad key or value.

    The message names the file and the key with its TOML table path
    (``look.detail_source``) and, for an unknown key or name, the closest
    valid one.
    """


def closest(name: str, valid: Iterable[str]) -> str | None:
    """The valid name closest to ``name``, or None when nothing is close.

    Compares against whole names and against their first ``_`` word, so that
    ``detial`` finds ``detail_source`` (difflib alone rates that pair too low).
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
    near = closest(name, valid)
    if near is not None:
        msg += f"; did you mean {near!r}?"
    return msg + f" (valid: {', '.join(valid)})"
