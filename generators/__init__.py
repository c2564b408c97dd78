"""Procedural tone-detail textures (pure NumPy / OpenCV, no GL).

Every generator is ``name(shape, *, ..., rng=None) -> (H, W, 4) float32``
following the texture contract of DESIGN.md: x (tone) along columns from
unlit (column 0) to lit, detail D along rows from full detail (row 0) to the
coarsest (last row); sRGB colour, straight alpha, values in [0, 1].

Generators register themselves in :mod:`generators._registry`; use
:func:`generate` to call one by name with validated parameters.
"""

from . import compose, effects, gradients, hatching, noise, stipple, xtoon  # noqa: F401  (registers)
from ._registry import Generator, Param, all_generators, generate, get, names
from ._validate import ParameterError

__all__ = ["Generator", "Param", "ParameterError", "all_generators", "generate", "get", "names"]
