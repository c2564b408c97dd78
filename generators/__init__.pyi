# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from . import color, compose, effects, gradients, hatching, noise, stipple, tam, xtoon
from ._catalog import (
    all_generators,
    animated_names,
    generate,
    get,
    make_art_maps,
    make_tam,
    names,
    tam_names,
)
from ._registry import Generator, Param, TamSpec
from ._validate import ParameterError
from .tam import tam_darkness

__all__ = [
    "Generator",
    "Param",
    "ParameterError",
    "TamSpec",
    "all_generators",
    "animated_names",
    "color",
    "compose",
    "effects",
    "generate",
    "get",
    "gradients",
    "hatching",
    "make_art_maps",
    "make_tam",
    "names",
    "noise",
    "stipple",
    "tam",
    "tam_darkness",
    "tam_names",
    "xtoon",
]
