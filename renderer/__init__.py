"""moderngl offscreen X-Toon / X^2-Toon renderer.

The public API is this module's ``__all__``: :class:`Renderer` renders a model with a
tone texture under a :class:`Look` (described once by the Look table,
:data:`tonekit.renderer.look.LOOK_FIELDS`, over the source tables of
:mod:`tonekit.renderer.sources`).
Imports only moderngl, trimesh, NumPy and tonekit's ground floor (``tonekit.core``); never
the rest of tonekit, nor generators. The names are imported when first used (they are
listed in ``__init__.pyi``), so ``import tonekit.renderer`` costs nothing and loads
neither moderngl nor trimesh until a renderer or a model file needs them.
"""

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
