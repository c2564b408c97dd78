# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from .run import DEFAULT_SIZE, GallerySummary, run_gallery
from .scene import SCENE_DIR, Control, Scene, load_scene, scene_names

__all__ = [
    "Control",
    "DEFAULT_SIZE",
    "GallerySummary",
    "SCENE_DIR",
    "Scene",
    "load_scene",
    "run_gallery",
    "scene_names",
]
