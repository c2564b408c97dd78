# The public API of the package: imported on first use (lazy_loader.attach_stub reads
# this file), and what type checkers read.

from .camera import Camera, Light
from .drawable import Drawable
from .errors import RendererError, ShaderError
from .frame import Frame
from .gbuffer import GBuffer
from .gpu import render_target_bytes
from .look import ALPHA_MODES, DETAIL_SOURCES, LOOK_FIELDS, X_SOURCES, Look, LookError, Outline
from .mesh import Mesh, MeshError, model_bounds
from .models import builtin_names, load_model, smoothed_normals
from .plan import FrameSettings
from .renderer import Renderer
from .tam import TonalArtMap

__all__ = [
    "ALPHA_MODES",
    "Camera",
    "DETAIL_SOURCES",
    "Drawable",
    "Frame",
    "FrameSettings",
    "GBuffer",
    "LOOK_FIELDS",
    "Light",
    "Look",
    "LookError",
    "Mesh",
    "MeshError",
    "Outline",
    "Renderer",
    "RendererError",
    "ShaderError",
    "TonalArtMap",
    "X_SOURCES",
    "builtin_names",
    "load_model",
    "model_bounds",
    "render_target_bytes",
    "smoothed_normals",
]
