# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from . import color, compose, effects, gradients, hatching, noise, stipple, tam, xtoon
from ._catalog import (
    all_generators,
    animated_names,
    generate,
    generators_json,
    get,
    make_art_maps,
    make_tam,
    names,
    tam_names,
)
from ._registry import Generator, Param, TamSpec, defaults_from
from ._validate import ParameterError
from .tam import TAM_ARGS, TAM_DETAIL, TAM_DETAIL_ROWS, TAM_LEVELS, tam_darkness

__all__ = [
    "Generator",
    "Param",
    "ParameterError",
    "TAM_ARGS",
    "TAM_DETAIL",
    "TAM_DETAIL_ROWS",
    "TAM_LEVELS",
    "TamSpec",
    "all_generators",
    "animated_names",
    "color",
    "compose",
    "defaults_from",
    "effects",
    "generate",
    "generators_json",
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
