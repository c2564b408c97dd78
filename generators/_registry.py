"""The generator registry: typed, ranged, documented parameters.

Every generator registers itself with :func:`register`. The registry is the
single source for validation, for ``tonekit texture list`` and for the
per-generator ``--help``, so a parameter is described exactly once.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import (
    ParameterError,
    as_rng,
    check_choice,
    check_color,
    check_frames,
    check_number,
    check_shape,
)

KINDS = ("float", "int", "bool", "choice", "color", "color4", "floats")


@dataclass(frozen=True)
class Param:
    """One generator parameter.

    ``kind`` is one of :data:`KINDS`. ``low``/``high`` bound numbers (and
    every item of ``floats``); ``choices`` lists the values of a ``choice``.
    """

    name: str
    kind: str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Param {self.name!r}: unknown kind {self.kind!r}")
        if self.kind == "choice" and not self.choices:
            raise ValueError(f"Param {self.name!r}: a choice needs choices")

    def validate(self, value):
        """Return ``value`` checked and normalised, or raise ParameterError."""
        n, k = self.name, self.kind
        if k in ("float", "int"):
            return check_number(value, n, low=self.low, high=self.high, integer=k == "int")
        if k == "bool":
            if isinstance(value, bool | np.bool_):
                return bool(value)
            raise ParameterError(f"{n}: expected true or false, got {value!r}")
        if k == "choice":
            return check_choice(value, n, self.choices)
        if k in ("color", "color4"):
            return check_color(value, n, alpha=k == "color4")
        # floats
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise ParameterError(f"{n}: expected a list of numbers, got {value!r}")
        if len(value) == 0:
            raise ParameterError(f"{n}: expected at least one number, got {value!r}")
        return tuple(
            check_number(v, f"{n}[{i}]", low=self.low, high=self.high) for i, v in enumerate(value)
        )

    def parse(self, text: str):
        """Parse a command-line string (``--set name=text``) and validate it."""
        k, t = self.kind, text.strip()
        try:
            if k == "float":
                value = float(t)
            elif k == "int":
                value = int(t)
            elif k == "bool":
                low = t.lower()
                if low in ("1", "true", "yes", "on"):
                    value = True
                elif low in ("0", "false", "no", "off"):
                    value = False
                else:
                    raise ValueError
            elif k == "floats":
                value = [float(p) for p in t.split(",") if p.strip()]
            else:  # choice and colours are parsed by their validators
                value = t
        except ValueError:
            expected = {
                "float": "a number",
                "int": "an integer",
                "bool": "true or false",
                "floats": "comma-separated numbers",
            }[k]
            raise ParameterError(f"{self.name}: expected {expected}, got {text!r}") from None
        return self.validate(value)

    def describe_range(self) -> str:
        if self.kind == "choice":
            return "|".join(self.choices)
        if self.kind in ("color", "color4"):
            return "#rrggbb" + ("[aa]" if self.kind == "color4" else "") + " or r,g,b"
        if self.low is None and self.high is None:
            return ""
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"[{lo}, {hi}]"

    def to_json(self) -> dict:
        default = self.default
        if isinstance(default, tuple):
            default = list(default)
        return {
            "name": self.name,
            "kind": self.kind,
            "default": default,
            "low": self.low,
            "high": self.high,
            "choices": list(self.choices) if self.choices else None,
            "doc": self.doc,
        }


@dataclass(frozen=True)
class TamSpec:
    """How a generator makes a tonal art map (TAM) instead of a tone texture.

    ``build(shape, *, levels, rng, **params)`` places the marks once and
    returns an art-map plan (see :mod:`generators.tam`); ``params`` is the
    TAM's own schema (the level count ``levels`` and the detail arguments
    are not in it: :func:`generators.make_tam` takes them directly).
    """

    build: Callable
    params: tuple[Param, ...]
    summary: str

    def param(self, name: str, *, owner: str = "") -> Param:
        for p in self.params:
            if p.name == name:
                return p
        names = [p.name for p in self.params]
        raise ParameterError(unknown_message("TAM parameter", name, names, owner=owner or None))

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def validate(self, params: dict[str, Any], *, owner: str = "") -> dict[str, Any]:
        """Merge ``params`` over the defaults, validating every given value."""
        out = self.defaults()
        for key, value in params.items():
            out[key] = self.param(key, owner=owner).validate(value)
        return out

    def to_json(self) -> dict:
        return {"summary": self.summary, "params": [p.to_json() for p in self.params]}


@dataclass(frozen=True)
class Generator:
    """A registered generator: the function plus its parameter schema."""

    name: str
    func: Callable[..., np.ndarray]
    params: tuple[Param, ...]
    summary: str
    category: str
    animated: bool = False
    figure: str | None = None
    #: The function takes ``progress(done, total)`` (see :meth:`__call__`).
    reports_progress: bool = False
    #: Set when the generator can also make a tonal art map (:func:`register_tam`).
    tam: TamSpec | None = None
    _by_name: dict = field(default_factory=dict, compare=False, repr=False)

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        names = [p.name for p in self.params]
        raise ParameterError(unknown_message("parameter", name, names, owner=self.name))

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def validate(self, params: dict[str, Any]) -> dict[str, Any]:
        """Merge ``params`` over the defaults, validating every given value."""
        out = self.defaults()
        for key, value in params.items():
            out[key] = self.param(key).validate(value)
        return out

    def __call__(
        self, shape, *, rng=None, frames: int | None = None, progress=None, **params
    ) -> np.ndarray:
        """Make the texture; ``progress(done, total)``, if given, is called as work completes.

        Only generators with :attr:`reports_progress` call it (per frame, per relaxation
        iteration...); for the others it is ignored. It never changes the result.
        """
        shape = check_shape(shape)
        rng = as_rng(rng)  # validated here once, so every generator gets a Generator
        values = self.validate(params)
        if progress is not None and self.reports_progress:
            values["progress"] = progress
        if frames is not None:
            frames = check_frames(frames)
            if not self.animated:
                raise ParameterError(
                    f"frames: generator {self.name!r} is not animated; "
                    f"animated generators: {', '.join(animated_names())}"
                )
            return self.func(shape, frames=frames, rng=rng, **values)
        return self.func(shape, rng=rng, **values)

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "category": self.category,
            "summary": self.summary,
            "animated": self.animated,
            "figure": self.figure,
            "params": [p.to_json() for p in self.params],
            "tam": self.tam.to_json() if self.tam is not None else None,
        }


_REGISTRY: dict[str, Generator] = {}


def register(
    name: str,
    *,
    params: Sequence[Param],
    summary: str,
    category: str,
    figure: str | None = None,
):
    """Decorator that adds a generator function to the registry.

    The function must have the signature ``func(shape, *, <params>, rng=None)``
    (plus ``frames=None`` for an animated generator, and optionally
    ``progress=None``, a ``progress(done, total)`` callback for long work); the
    parameter names in ``params`` must match its other keyword arguments exactly.
    """

    def deco(func):
        sig = inspect.signature(func)
        kw = {p for p in sig.parameters if p not in ("shape", "rng", "frames", "progress")}
        declared = {p.name for p in params}
        if kw != declared:
            raise ValueError(
                f"generator {name!r}: signature keywords {sorted(kw)} "
                f"do not match declared params {sorted(declared)}"
            )
        for p in params:
            default = sig.parameters[p.name].default
            if default is not inspect.Parameter.empty and default != p.default:
                raise ValueError(f"generator {name!r}: default of {p.name!r} differs")
        if name in _REGISTRY:
            raise ValueError(f"generator {name!r} registered twice")
        _REGISTRY[name] = Generator(
            name=name,
            func=func,
            params=tuple(params),
            summary=summary,
            category=category,
            animated="frames" in sig.parameters,
            figure=figure,
            reports_progress="progress" in sig.parameters,
        )
        return func

    return deco


def register_tam(name: str, *, params: Sequence[Param], summary: str):
    """Decorator that gives the registered generator ``name`` a TAM builder.

    The builder has the signature ``build(shape, *, levels, <params>, rng=None)``
    and returns an art-map plan (:mod:`generators.tam`); the names in
    ``params`` must match its other keyword arguments exactly, as for
    :func:`register`. Register the generator itself first.
    """

    def deco(build):
        gen = get(name)
        sig = inspect.signature(build)
        kw = {p for p in sig.parameters if p not in ("shape", "levels", "rng")}
        declared = {p.name for p in params}
        if kw != declared:
            raise ValueError(
                f"TAM of {name!r}: signature keywords {sorted(kw)} "
                f"do not match declared params {sorted(declared)}"
            )
        for p in params:
            default = sig.parameters[p.name].default
            if default is not inspect.Parameter.empty and default != p.default:
                raise ValueError(f"TAM of {name!r}: default of {p.name!r} differs")
        if gen.tam is not None:
            raise ValueError(f"generator {name!r} has a TAM registered twice")
        spec = TamSpec(build=build, params=tuple(params), summary=summary)
        _REGISTRY[name] = dataclasses.replace(gen, tam=spec)
        return build

    return deco


def tam_names() -> list[str]:
    """Names of the generators that can make a tonal art map."""
    return sorted(n for n, g in _REGISTRY.items() if g.tam is not None)


def unknown_message(what: str, name: str, valid: Sequence[str], *, owner: str | None = None) -> str:
    """'unknown X 'foo'; did you mean 'bar'? valid: ...' — used for every name lookup."""
    where = f" for {owner!r}" if owner else ""
    msg = f"unknown {what} {name!r}{where}"
    close = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    if close:
        msg += f"; did you mean {close[0]!r}?"
    return msg + f" (valid: {', '.join(sorted(valid))})"


def get(name: str) -> Generator:
    """Look a generator up by name; an unknown name suggests the closest."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ParameterError(unknown_message("generator", name, list(_REGISTRY))) from None


def names() -> list[str]:
    return sorted(_REGISTRY)


def animated_names() -> list[str]:
    return sorted(n for n, g in _REGISTRY.items() if g.animated)


def all_generators() -> list[Generator]:
    return [_REGISTRY[n] for n in names()]


def generate(name: str, shape, *, rng=None, frames: int | None = None, **params) -> np.ndarray:
    """Make a texture by generator name: ``generate("hatching", (64, 256), rng=1)``."""
    return get(name)(shape, rng=rng, frames=frames, **params)
