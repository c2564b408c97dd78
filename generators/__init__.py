"""Procedural tone-detail textures (pure NumPy / OpenCV, no GL).

Every generator is ``name(shape, *, ..., rng=None) -> (H, W, 4) float32``
following the texture contract (README, "Conventions"): x (tone) along columns from
unlit (column 0) to lit, detail D along rows from full detail (row 0) to the
coarsest (last row); sRGB colour, straight alpha, values in [0, 1].

Generators register themselves in :mod:`tonekit.generators._registry`; use
:func:`generate` to call one by name with validated parameters. Nothing is imported
with the package: a generator's module loads when that generator is first used (the
catalog, :mod:`tonekit.generators._catalog`, knows which module registers which).

``hatching`` and ``stipple`` also make tonal art maps, ``(L, H, W, 4)``
(nested, tileable tone levels, lightest first): :func:`make_tam` by name,
and :func:`make_art_maps` for their drawn mip chain with detail rows; see
:mod:`tonekit.generators.tam` for the array contract.
"""

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
