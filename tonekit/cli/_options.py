"""Options shared by the sub-commands: sizes, vectors, ``--set key=value``, ``-q``,
``--max-memory``, ``--passes``, each with a type that checks its value while click parses
(a refusal is a usage error, exit status 2), and :class:`Params`, the read-once view of
what click parsed that a command builds its typed request from."""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import click
from click.shell_completion import CompletionItem

from tonekit import budget
from tonekit.core.params import Param, ParamError, unknown
from tonekit.errors import BudgetError

from ._common import QUIET_ENV
from ._names import NameType


class Params(Mapping[str, Any]):
    """The values click parsed for a command, read (never removed) by the builders of its
    typed request; :meth:`check_all_read` says which option no builder read (a bug: an
    option that does nothing).

    Examples
    --------
    >>> p = Params({"size": (64, 64), "quiet": False})
    >>> p["size"]
    (64, 64)
    >>> p.check_all_read()
    Traceback (most recent call last):
    ...
    AssertionError: options no request reads: quiet
    """

    def __init__(self, values: Mapping[str, Any]):
        self._values = dict(values)
        self._read: set[str] = set()

    def __getitem__(self, key: str) -> Any:
        value = self._values[key]
        self._read.add(key)
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def check_all_read(self) -> None:
        unread = sorted(set(self._values) - self._read)
        assert not unread, f"options no request reads: {', '.join(unread)}"


class DescriptorType(click.ParamType):
    """A command-line value parsed and checked by its parameter descriptor
    (:meth:`tonekit.core.params.Param.parse`): the camera table's options, the Look
    table's numbers and colours. A refused value is a usage error that says what the
    parameter takes and echoes the text as typed.

    ``auto``: what an automatic parameter's ``auto`` parses to (None would read as "not
    given"; the Look's data form writes ``"auto"``).

    Examples
    --------
    >>> fov = Param("fov", "float", 40.0, "field of view", low=1.0, high=179.0)
    >>> DescriptorType(fov).convert("30", None, None)
    30.0
    >>> DescriptorType(fov).convert("200", None, None)
    Traceback (most recent call last):
    ...
    click.exceptions.BadParameter: expected a number in [1, 179], got '200'
    """

    def __init__(self, descriptor: Param, *, auto=None):
        self.descriptor = descriptor
        self.auto = auto
        d = descriptor
        self.name = ",".join(d.items).upper() if d.items else d.kind

    def convert(self, value, param, ctx):
        if not isinstance(value, str):
            return value
        d = self.descriptor
        try:
            parsed = d.parse(value)
        except ParamError:
            forms = f" ({d.describe_range()})" if d.kind == "color" else ""
            self.fail(f"expected {d.expected()}{forms}, got {value!r}", param, ctx)
        return self.auto if parsed is None and d.auto else parsed


class SizeType(click.ParamType):
    """``WxH`` (e.g. ``256x128``) -> ``(width, height)``."""

    name = "WxH"

    def __init__(self, max_side: int = 16384):
        self.max_side = max_side

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(value))
        if not m:
            self.fail(f"expected WIDTHxHEIGHT such as 256x128, got {value!r}", param, ctx)
        w, h = int(m.group(1)), int(m.group(2))
        if not (1 <= w <= self.max_side and 1 <= h <= self.max_side):
            self.fail(f"each side must be in [1, {self.max_side}], got {value!r}", param, ctx)
        return w, h


class VectorType(click.ParamType):
    """``X,Y,Z`` -> a tuple of ``n`` floats."""

    name = "X,Y,Z"

    def __init__(self, n: int = 3):
        self.n = n

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            parts = tuple(float(p) for p in str(value).split(","))
        except ValueError:
            parts = ()
        if len(parts) != self.n or not all(map(_finite, parts)):
            self.fail(f"expected {self.n} comma-separated numbers, got {value!r}", param, ctx)
        return parts


def _finite(v: float) -> bool:
    return v == v and abs(v) != float("inf")


class FiniteFloat(click.ParamType):
    """A float that is neither NaN nor infinite."""

    name = "float"

    def convert(self, value, param, ctx):
        try:
            v = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not _finite(v):
            self.fail(f"{value!r}: must be finite", param, ctx)
        return v


#: ``render`` and ``export``: the animated texture's time offset.
TIME_OPTION = click.option(
    "--time",
    "time_",
    type=FiniteFloat(),
    default=0.0,
    help="Texture time offset in frames (animated textures).",
)


class Assignment(click.ParamType):
    """``KEY=VALUE`` (``--set``, ``--param``, ``--channel``), checked for its form while
    click parses and kept as typed (:func:`split_assignment` splits it). ``keys``: when
    given, a callable that returns the names KEY may be; another is refused with the
    closest ones ("did you mean"), ``what`` naming them in the message. ``complete``: where
    the keys depend on other options (``--set``: the generator's), a callable that returns
    them from the context parsed so far, for shell completion only.

    Examples
    --------
    >>> Assignment().convert("levels=3", None, None)
    'levels=3'
    >>> Assignment(keys=lambda: ["z_min", "r"], what="parameter").convert("z_mn=1", None, None)
    Traceback (most recent call last):
    ...
    click.exceptions.BadParameter: unknown parameter 'z_mn'; did you mean 'z_min'? (valid: z_min, r)
    """

    def __init__(self, *, keys=None, complete=None, what: str = "key", metavar: str = "KEY=VALUE"):
        self.keys = keys
        self.complete = complete
        self.what = what
        self.name = metavar

    def convert(self, value, param, ctx):
        key, sep, _ = str(value).partition("=")
        if not sep or not key.strip():
            self.fail(f"expected {self.name}, got {value!r}", param, ctx)
        if self.keys is not None and key.strip() not in (valid := list(self.keys())):
            self.fail(unknown(self.what, key.strip(), valid), param, ctx)
        return value

    def shell_complete(self, ctx, param, incomplete: str):
        if "=" in incomplete:
            return []
        if self.keys is not None:
            keys = self.keys()
        elif self.complete is not None:
            keys = self.complete(ctx)
        else:
            return []
        return [CompletionItem(f"{k}=") for k in keys if k.startswith(incomplete)]


def split_assignment(text: str, option: str = "--set") -> tuple[str, str]:
    """``'key=value'`` -> ``('key', 'value')`` with a clear error otherwise."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise click.BadParameter(f"expected key=value, got {text!r}", param_hint=option)
    return key.strip(), value


def parse_generator_sets(gen, assignments, option: str = "--set") -> dict:
    """Parse repeated ``--set key=value`` through a schema with ``param(name)``: a
    generator's, or its tonal art map's (``tonekit.generators.get(name).tam``).

    An unknown key (with the closest ones) or a refused value is a usage error naming
    ``option``: it is the command line that is wrong."""
    params = {}
    for text in assignments:
        key, value = split_assignment(text, option)
        with refused_as_usage(option):
            params[key] = gen.param(key).parse(value)
    return params


@contextmanager
def refused_as_usage(option: str) -> Iterator[None]:
    """A parameter descriptor's refusal (:class:`~tonekit.core.params.ParamError`) of a
    value typed for ``option``, as the usage error (exit status 2) naming the option."""
    try:
        yield
    except ParamError as exc:
        raise click.BadParameter(str(exc), param_hint=option) from None


class MemorySize(click.ParamType):
    """``--max-memory``: a size such as ``8G`` or ``512M`` (:func:`tonekit.budget.parse_bytes`),
    kept as typed; a malformed size is a usage error."""

    name = "SIZE"

    def convert(self, value, param, ctx):
        try:
            budget.parse_bytes(value)
        except BudgetError as exc:
            self.fail(str(exc).removeprefix("--max-memory: "), param, ctx)
        return value


def _channel_maps() -> list[str]:
    return ["auto", *importlib.import_module("tonekit.passes.maps").map_names()]


#: ``--passes``: the channel map of a passes file (``tonekit shade``, ``analyze --aov``).
PASSES_MAP_OPTION = click.option(
    "--passes",
    "passes_map",
    type=NameType("channel map", _channel_maps, files=True),
    default="auto",
    show_default=True,
    metavar="auto|tonekit|blender|MAP.toml",
    help="Channel map: where each pass is in the file's channels (tonekit passes).",
)

SIZE = SizeType()
VECTOR3 = VectorType(3)


quiet_option = click.option(
    "-q",
    "--quiet",
    is_flag=True,
    help="No progress bar (bars are drawn only when stderr is a terminal; "
    f"{QUIET_ENV}=1 also silences them).",
)

max_memory_option = click.option(
    "--max-memory",
    "max_memory",
    type=MemorySize(),
    default=None,
    help="Memory budget for the work, e.g. 8G or 512M; refused before allocating when over "
    f"(default: ${budget.ENV_VAR}, else {budget.format_bytes(budget.DEFAULT_MAX_MEMORY)}).",
)
