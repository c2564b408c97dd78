"""The generator catalog: which module registers each generator, so a generator's module is
imported when that generator is first used, not with the package.

``import tonekit.generators`` imports no generator. :func:`names` answers from
:data:`MODULES` alone; :func:`get` (and :func:`generate`, :func:`make_tam`,
:func:`make_art_maps`, which take a name) import the one module that registers the
generator: ``get("cel")`` loads the gradients, and only the hatching and stipple
modules bring SciPy and OpenCV. What needs every generator (:func:`all_generators`,
:func:`tam_names`, :func:`animated_names`) imports them all.

The generators still register themselves (:func:`tonekit.generators._registry.register`);
this table only says where. A test imports every module and checks that the table lists
exactly what they register.

Examples
--------
>>> "hatching" in names() and "cel" in names()
True
>>> get("cel").category
'gradient'
>>> get("hatchin")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
tonekit.generators._validate.ParameterError: unknown generator 'hatchin'; did you mean ...
"""

from __future__ import annotations

import functools
import importlib

import numpy as np

from tonekit.core.params import unknown

from . import _registry, tam
from ._registry import Generator
from ._validate import ParameterError

#: Module -> the generators it registers.
MODULES: dict[str, tuple[str, ...]] = {
    "tonekit.generators.gradients": ("cel", "gradient", "transparent_gradient"),
    "tonekit.generators.noise": ("noise",),
    "tonekit.generators.xtoon": (
        "xtoon_aerial",
        "xtoon_backlight",
        "xtoon_ghost",
        "xtoon_highlight",
        "xtoon_lod",
    ),
    "tonekit.generators.effects": (
        "dissolve",
        "hologram",
        "inverse_lighting",
        "metallic_sheen",
        "self_shadow",
    ),
    "tonekit.generators.hatching": ("hatching",),
    "tonekit.generators.stipple": ("stipple",),
    "tonekit.generators.compose": ("alpha_ramp", "blend_detail", "colorize", "quantize"),
}
#: Generator name -> its module.
MODULE_OF: dict[str, str] = {name: module for module, ns in MODULES.items() for name in ns}


def load(name: str) -> None:
    """Import the module that registers generator ``name``; an unknown name is an error
    that suggests the closest one."""
    module = MODULE_OF.get(name)
    if module is None:
        raise ParameterError(unknown("generator", name, sorted(MODULE_OF)))
    importlib.import_module(module)


def load_all() -> None:
    """Import every generator module."""
    for module in MODULES:
        importlib.import_module(module)


def names() -> list[str]:
    """Every generator's name, sorted (nothing is imported)."""
    return sorted(MODULE_OF)


def get(name: str) -> Generator:
    """The registered :class:`~tonekit.generators.Generator` ``name`` (its module imported)."""
    load(name)
    return _registry.get(name)


def generate(name: str, shape, *, rng=None, frames: int | None = None, **params) -> np.ndarray:
    """Make a texture by generator name: ``generate("hatching", (64, 256), rng=1)``."""
    gen = get(name)
    if frames is not None and not gen.animated:
        load_all()  # the error lists every animated generator
    return gen(shape, rng=rng, frames=frames, **params)


def all_generators() -> list[Generator]:
    """Every generator (all of their modules imported), sorted by name."""
    load_all()
    return _registry.all_generators()


def generators_json() -> list[dict]:
    """Every generator and its parameter schema as JSON: what ``tonekit texture list
    --json`` prints and ``tonekit studio`` serves at ``GET /api/generators``.

    Examples
    --------
    >>> [g["name"] for g in generators_json()] == names()
    True
    """
    return [g.to_json() for g in all_generators()]


def tam_names() -> list[str]:
    """Names of the generators that can make a tonal art map."""
    load_all()
    return _registry.tam_names()


def animated_names() -> list[str]:
    """Names of the animated generators."""
    load_all()
    return _registry.animated_names()


def _by_name(func):
    """``func(name, ...)`` of :mod:`.tam`, with generator ``name``'s module imported first."""

    @functools.wraps(func)
    def call(name, *args, **kwargs):
        if get(name).tam is None:
            load_all()  # the error lists every generator with a TAM
        return func(name, *args, **kwargs)

    return call


make_tam = _by_name(tam.make_tam)
make_art_maps = _by_name(tam.make_art_maps)
