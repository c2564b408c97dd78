"""The paper's figures as scene files, and the script that reproduces and checks them.

``python gallery/reproduce.py`` or ``tonekit gallery`` renders every scene in
``gallery/scenes/``, measures each figure's signature with
:mod:`tonekit.analysis`, checks it against the expectation written in the
scene file, renders and measures the scene's negative controls (deliberately
wrong renders the signature must reject) and writes images, textures,
``metrics.json``, ``table1.md`` and an offline ``index.html``. A figure passes
when its render meets every expectation and every control is rejected.
"""

import lazy_loader as _lazy

# The names of __init__.pyi, each imported when first used.
__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
