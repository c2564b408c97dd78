"""Option values that are names: checked while click parses, with "did you mean", completed.

Every name a command line gives (a choice value, a preset, a generator, a built-in model)
is checked here, while click converts the option, so that an unknown name is a usage error
(exit status 2) with the closest valid names (:func:`tonekit.core.params.unknown`, the one
"did you mean" of the project), and the shell completes the same names
(:meth:`NameType.shell_complete`).

- :class:`Choice`: click's ``Choice`` whose refusal says "did you mean".
- :class:`NameType`: a name from a table read when first needed (the presets, the
  generators, the built-in models), optionally a file instead; a file is checked by the
  code that reads it (a missing or broken file is a bad input, exit status 1).
- :data:`PRESET`, :data:`GENERATOR`, :data:`MODEL`: the name types of ``--preset``,
  ``--generator`` and a MODEL argument.

Examples
--------
>>> Choice(["lambert", "half_lambert"]).convert("lamber", None, None)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
click.exceptions.BadParameter: unknown choice 'lamber'; did you mean 'lambert'? (valid: ...)
>>> GENERATOR.convert("hatchin", None, None)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
click.exceptions.BadParameter: unknown generator 'hatchin'; did you mean 'hatching'? (valid: ...)
>>> MODEL.convert("builtin:spto", None, None)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
click.exceptions.BadParameter: unknown built-in model 'builtin:spto'; did you mean...
>>> MODEL.convert("models/duck.obj", None, None)  # a file: its reader checks it
'models/duck.obj'
"""

# A name type is imported by every command module and by shell completion: the tables
# are imported when a name is checked or completed, never at import time.

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Sequence

import click
from click.shell_completion import CompletionItem

from tonekit.core.params import unknown


class Choice(click.Choice):
    """``click.Choice`` whose refusal names the closest choices ("did you mean")."""

    def convert(self, value, param, ctx):
        try:
            return super().convert(value, param, ctx)
        except click.BadParameter:  # click's list of choices, without the closest
            self.fail(unknown("choice", value, self.choices), param, ctx)


def looks_like_file(value: str) -> bool:
    """Whether ``value`` reads as a path, not a name: a folder separator, an extension, or
    a file of that name here."""
    return "/" in value or "\\" in value or "." in value or os.path.exists(value)


class NameType(click.ParamType):
    """A name from a table (read by ``names()`` when first needed), or a file.

    ``what`` names the table in messages (``unknown preset 'x'``); ``prefix`` is written
    before each name (``builtin:``); with ``files`` a value that reads as a path
    (:func:`looks_like_file`) is passed on as given, for the code that reads it.
    """

    def __init__(
        self,
        what: str,
        names: Callable[[], Sequence[str]],
        *,
        prefix: str = "",
        files: bool = False,
        metavar: str = "NAME",
    ):
        self.what = what
        self._names = names
        self.prefix = prefix
        self.files = files
        self.name = metavar

    def names(self) -> list[str]:
        """The valid values, each with its prefix."""
        return [self.prefix + n for n in self._names()]

    def convert(self, value, param, ctx):
        if not isinstance(value, str):
            return value
        bare = self._names()
        if value.removeprefix(self.prefix) in bare and value.startswith(self.prefix):
            return value
        if self.files and self._is_file(value):
            return value  # a file: whoever reads it checks it
        self.fail(unknown(self.what, value, bare, prefix=self.prefix), param, ctx)

    def _is_file(self, value: str) -> bool:
        if self.prefix:  # builtin:NAME is a name, anything else a file (``spot``: a name too)
            bare_name = value in self._names() and not os.path.exists(value)
            return not value.startswith(self.prefix) and not bare_name
        return looks_like_file(value)

    def shell_complete(self, ctx, param, incomplete: str) -> list[CompletionItem]:
        items = [CompletionItem(n) for n in self.names() if n.startswith(incomplete)]
        if self.files and not (self.prefix and incomplete.startswith(self.prefix)):
            items.append(CompletionItem(incomplete, type="file"))  # and the shell's files
        return items


class NameList(NameType):
    """Comma-separated names from a table (``--only fig01,fig12``): each checked, with
    "did you mean", as :class:`NameType` checks one; converts to a list."""

    def convert(self, value, param, ctx):
        if not isinstance(value, str):
            return value
        items = [v.strip() for v in value.split(",") if v.strip()]
        if not items:
            self.fail(f"expected {self.what} names separated by commas, got {value!r}", param, ctx)
        return [super(NameList, self).convert(v, param, ctx) for v in items]

    def shell_complete(self, ctx, param, incomplete: str) -> list[CompletionItem]:
        done, _, last = incomplete.rpartition(",")
        head = done + "," if done else ""
        return [CompletionItem(head + n) for n in self.names() if n.startswith(last)]


def _table(module: str, attr: str) -> Callable[[], list[str]]:
    """``module.attr()``, imported when first called."""

    def names() -> list[str]:
        return list(getattr(importlib.import_module(module), attr)())

    return names


#: ``--preset NAME|FILE``: a shipped preset, or a preset file.
PRESET = NameType(
    "preset", _table("tonekit.presets", "preset_names"), files=True, metavar="NAME|FILE"
)
#: ``--generator NAME``: a registered generator.
GENERATOR = NameType("generator", _table("tonekit.generators", "names"))
#: ``MODEL``: a model file or ``builtin:NAME``.
MODEL = NameType(
    "built-in model",
    _table("tonekit.renderer.models", "builtin_names"),
    prefix="builtin:",
    files=True,
    metavar="[MODEL|builtin:NAME]",
)
