"""The generator registry: typed, ranged, documented parameters.

Every generator registers itself with :func:`register` when its module is imported; the
lookups here see the generators registered so far, and the package's (the catalog,
:mod:`tonekit.generators._catalog`) import the module a name needs first. The registry is the
single source for validation, for ``tonekit texture list`` (and its JSON,
:func:`tonekit.generators.generators_json`) and for the per-generator ``--help``, so a parameter is
described exactly once: its :class:`~tonekit.core.params.Param` holds its kind, range,
doc and default, and the function's signature takes the default from it
(:func:`defaults_from`).
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tonekit.core import params as _params
from tonekit.core.params import Param, unknown

from ._tam import TAM_ARGS
from ._validate import ParameterError, as_rng, check_frames, check_shape

__all__ = [
    "Generator",
    "Param",
    "TamSpec",
    "all_generators",
    "animated_names",
    "check_values",
    "defaults_from",
    "generate",
    "get",
    "names",
    "register",
    "register_tam",
    "tam_names",
]

#: Keyword arguments of a generator function that are not parameters of its schema.
_CALL_ARGS = ("shape", "rng", "frames", "progress")


def defaults_from(params: Sequence[Param], *, what: str = "", exempt: Sequence[str] = ()):
    """Decorator: the function's keyword defaults are those of ``params`` (written once).

    Every keyword-only argument of the function that ``params`` names must be written
    *without* a default (``def hatching(shape, *, width, length, rng=None)``): the default
    comes from the :class:`Param` and is installed as the function's ``__kwdefaults__``, so
    ``help()``, :func:`inspect.signature` and IDEs show it and a direct call uses it. A
    default restated in the signature is refused when the module is imported, so a second
    copy cannot drift. ``exempt``: keyword-only arguments that are no parameters
    (``levels`` of a TAM builder).
    """
    table = {p.name: p for p in params}

    def deco(func):
        owner = what or f"{func.__module__}.{func.__qualname__}"
        sig = inspect.signature(func)
        for arg in sig.parameters.values():
            if arg.kind is not inspect.Parameter.KEYWORD_ONLY or arg.name in exempt:
                continue
            has_default = arg.default is not inspect.Parameter.empty
            if arg.name in table and has_default:
                raise ValueError(
                    f"{owner}: the default of {arg.name!r} is written in the signature; it "
                    f"is the Param table's ({table[arg.name].default!r}): write {arg.name!r} "
                    "without one"
                )
        func.__kwdefaults__ = {
            **(func.__kwdefaults__ or {}),
            **{n: p.default for n, p in table.items() if n in sig.parameters},
        }
        return func

    return deco


def _check_signature(func, params: Sequence[Param], what: str, *, call_args) -> None:
    """The function's keywords (besides ``call_args``) are exactly the declared params."""
    sig = inspect.signature(func)
    kw = {p for p in sig.parameters if p not in call_args}
    declared = {p.name for p in params}
    if kw != declared:
        raise ValueError(
            f"{what}: signature keywords {sorted(kw)} do not match declared params "
            f"{sorted(declared)}"
        )


def check_values(params: Sequence[Param], values: dict[str, Any]) -> dict[str, Any]:
    """``values`` (some of ``params``) validated, for a function called directly."""
    return _params.check_table(params, values, what="parameter", error=ParameterError, fill=False)


def _find(params, name: str, what: str, owner: str) -> Param:
    return _params.find(params, name, what=what, owner=owner, error=ParameterError)


def _validate(params, values: dict[str, Any], what: str, owner: str) -> dict[str, Any]:
    return _params.check_table(params, values, what=what, owner=owner, error=ParameterError)


@dataclass(frozen=True)
class TamSpec:
    """How a generator makes a tonal art map (TAM) instead of a tone texture.

    ``build(shape, *, levels, rng, **params)`` places the marks once and
    returns an art-map plan (see :mod:`tonekit.generators.tam`); ``params`` is the
    TAM's own schema (the level count ``levels`` and the detail arguments
    are not in it: :func:`tonekit.generators.make_tam` takes them directly, their
    descriptors are :data:`tonekit.generators.tam.TAM_ARGS`).
    """

    build: Callable
    params: tuple[Param, ...]
    summary: str
    generator: str = ""

    def param(self, name: str, *, owner: str = "") -> Param:
        return _find(self.params, name, "TAM parameter", f"for {owner or self.generator!r}")

    def defaults(self) -> dict[str, Any]:
        return _params.defaults(self.params)

    def validate(self, params: dict[str, Any], *, owner: str = "") -> dict[str, Any]:
        """Merge ``params`` over the defaults, validating every given value."""
        return _validate(self.params, params, "TAM parameter", f"for {owner or self.generator!r}")

    def to_json(self) -> dict:
        return {
            "summary": self.summary,
            "params": [p.to_json() for p in self.params],
            # levels, detail_rows, detail: what make_tam / make_art_maps take besides params
            "args": [p.to_json() for p in TAM_ARGS],
        }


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
        return _find(self.params, name, "parameter", f"for generator {self.name!r}")

    def defaults(self) -> dict[str, Any]:
        return _params.defaults(self.params)

    def validate(self, params: dict[str, Any]) -> dict[str, Any]:
        """Merge ``params`` over the defaults, validating every given value."""
        return _validate(self.params, params, "parameter", f"for generator {self.name!r}")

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
    parameter names in ``params`` must match its other keyword arguments exactly, and
    are written without defaults: the defaults are the params' (:func:`defaults_from`).
    """

    def deco(func):
        what = f"generator {name!r}"
        _check_signature(func, params, what, call_args=_CALL_ARGS)
        defaults_from(params, what=what)(func)
        if name in _REGISTRY:
            raise ValueError(f"generator {name!r} registered twice")
        sig = inspect.signature(func)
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
    and returns an art-map plan (:mod:`tonekit.generators.tam`); the names in
    ``params`` must match its other keyword arguments exactly and are written without
    defaults, as for :func:`register`. Register the generator itself first.
    """

    def deco(build):
        gen = get(name)
        what = f"TAM of {name!r}"
        _check_signature(build, params, what, call_args=("shape", "levels", "rng"))
        defaults_from(params, what=what, exempt=("levels",))(build)
        if gen.tam is not None:
            raise ValueError(f"generator {name!r} has a TAM registered twice")
        spec = TamSpec(build=build, params=tuple(params), summary=summary, generator=name)
        _REGISTRY[name] = dataclasses.replace(gen, tam=spec)
        return build

    return deco


def tam_names() -> list[str]:
    """Names of the generators that can make a tonal art map."""
    return sorted(n for n, g in _REGISTRY.items() if g.tam is not None)


def get(name: str) -> Generator:
    """Look a generator up by name; an unknown name suggests the closest."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ParameterError(unknown("generator", name, names())) from None


def names() -> list[str]:
    return sorted(_REGISTRY)


def animated_names() -> list[str]:
    return sorted(n for n, g in _REGISTRY.items() if g.animated)


def all_generators() -> list[Generator]:
    return [_REGISTRY[n] for n in names()]


def generate(name: str, shape, *, rng=None, frames: int | None = None, **params) -> np.ndarray:
    """Make a texture by generator name: ``generate("hatching", (64, 256), rng=1)``."""
    return get(name)(shape, rng=rng, frames=frames, **params)
