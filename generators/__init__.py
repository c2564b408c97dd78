"""Procedural tone-detail textures (pure NumPy / OpenCV, no GL).

Every generator is ``name(shape, *, ..., rng=None) -> (H, W, 4) float32``
following the texture contract (README, "Conventions"): x (tone) along columns from
unlit (column 0) to lit, detail D along rows from full detail (row 0) to the
coarsest (last row); sRGB colour, straight alpha, values in [0, 1].

Generators register themselves in :mod:`generators._registry`; use
:func:`generate` to call one by name with validated parameters.

``hatching`` and ``stipple`` also make tonal art maps, ``(L, H, W, 4)``
(nested, tileable tone levels, lightest first): :func:`make_tam` by name,
and :func:`make_art_maps` for their drawn mip chain with detail rows; see
:mod:`generators.tam` for the array contract.
"""

from . import compose, effects, gradients, hatching, noise, stipple, xtoon  # noqa: F401  (registers)
from ._registry import (
    Generator,
    Param,
    TamSpec,
    all_generators,
    defaults_from,
    generate,
    generators_json,
    get,
    names,
    tam_names,
)
from ._validate import ParameterError
from .tam import (
    TAM_ARGS,
    TAM_DETAIL,
    TAM_DETAIL_ROWS,
    TAM_LEVELS,
    make_art_maps,
    make_tam,
    tam_darkness,
)

__all__ = [
    "TAM_ARGS",
    "TAM_DETAIL",
    "TAM_DETAIL_ROWS",
    "TAM_LEVELS",
    "Generator",
    "Param",
    "ParameterError",
    "TamSpec",
    "all_generators",
    "defaults_from",
    "generate",
    "generators_json",
    "get",
    "make_art_maps",
    "make_tam",
    "names",
    "tam_darkness",
    "tam_names",
]
