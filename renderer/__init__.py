"""moderngl offscreen X-Toon / X^2-Toon renderer.

See ``/work/notes/renderer_api.md`` (the public API) and DESIGN.md ("Renderer shape").
Imports only moderngl, trimesh and NumPy; never tonekit or generators.
"""

from .camera import Camera, Light
from .errors import RendererError, ShaderError
from .frame import Frame
from .look import ALPHA_MODES, DETAIL_SOURCES, X_SOURCES, Look, Outline
from .mesh import Mesh, MeshError, model_bounds
from .models import builtin_names, load_model, smoothed_normals
from .renderer import Renderer

__all__ = [
    "ALPHA_MODES",
    "DETAIL_SOURCES",
    "X_SOURCES",
    "Camera",
    "Frame",
    "Light",
    "Look",
    "Mesh",
    "MeshError",
    "Outline",
    "Renderer",
    "RendererError",
    "ShaderError",
    "builtin_names",
    "load_model",
    "model_bounds",
    "smoothed_normals",
]
