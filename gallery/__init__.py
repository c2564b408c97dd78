"""The paper's figures as scene files, and the script that reproduces and checks them.

``python gallery/reproduce.py`` or ``tonekit gallery`` renders every scene in
``gallery/scenes/``, measures each figure's signature with
:mod:`tonekit.analysis`, checks it against the expectation written in the
scene file, renders and measures the scene's negative controls (deliberately
wrong renders the signature must reject) and writes images, textures,
``metrics.json``, ``table1.md`` and an offline ``index.html``. A figure passes
when its render meets every expectation and every control is rejected.
"""

from .run import DEFAULT_SIZE, GallerySummary, run_gallery
from .scene import SCENE_DIR, Control, Scene, load_scene, scene_names

__all__ = [
    "DEFAULT_SIZE",
    "SCENE_DIR",
    "Control",
    "GallerySummary",
    "Scene",
    "load_scene",
    "run_gallery",
    "scene_names",
]
