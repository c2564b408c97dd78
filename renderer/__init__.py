"""moderngl offscreen X-Toon / X^2-Toon renderer.

The public API is this module's ``__all__``: :class:`Renderer` renders a model with a
tone texture under a :class:`Look` (described once by the Look table,
:data:`renderer.look.LOOK_FIELDS`, over the source tables of :mod:`renderer.sources`).
Imports only moderngl, trimesh and NumPy; never tonekit or generators.
"""

from .camera import Camera, Light
from .drawable import Drawable
from .errors import RendererError, ShaderError
from .frame import Frame
from .gbuffer import GBuffer
from .look import ALPHA_MODES, DETAIL_SOURCES, LOOK_FIELDS, X_SOURCES, Look, LookError, Outline
from .mesh import Mesh, MeshError, model_bounds
from .models import builtin_names, load_model, smoothed_normals
from .plan import FrameSettings
from .renderer import Renderer
from .tam import TonalArtMap

__all__ = [
    "ALPHA_MODES",
    "DETAIL_SOURCES",
    "LOOK_FIELDS",
    "X_SOURCES",
    "LookError",
    "Camera",
    "Drawable",
    "Frame",
    "FrameSettings",
    "GBuffer",
    "Light",
    "Look",
    "Mesh",
    "MeshError",
    "Outline",
    "Renderer",
    "RendererError",
    "ShaderError",
    "TonalArtMap",
    "builtin_names",
    "load_model",
    "model_bounds",
    "smoothed_normals",
]
