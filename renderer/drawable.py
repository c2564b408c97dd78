"""What a frame of several objects draws: :class:`Drawable` items, each meshes with one look.

A scene (``tonekit.scenes``) turns each of its objects (or each of an object's materials
that has a look of its own) into a :class:`Drawable`; :meth:`tonekit.renderer.Renderer.render_scene`
draws them all in one frame, one depth buffer, each with its own program and tone texture.
Drawables that share a look and a tone texture are drawn as one batch (one program setup,
their meshes one after the other), see :func:`batches`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import RendererError
from .look import Look
from .mesh import Mesh, model_bounds

#: Shape abstractions that read their object's own bounds (a batch shares one set).
_OWN_BOUNDS_SHAPES = frozenset({"sphere", "ellipsoid"})


@dataclass(frozen=True)
class Drawable:
    """Meshes (world space) drawn with one look and tone texture.

    Attributes
    ----------
    meshes : tuple of Mesh, world-space vertices (the object's transform applied).
    tone : the tone texture ((H, W, 4) or (F, H, W, 4) float) or tonal art map the look samples.
    look : tonekit.renderer.Look (its background, samples and outline are the frame's instead:
        :class:`tonekit.renderer.plan.FrameSettings`).
    object : the index the AOV ``object`` holds where these meshes are nearest.
    name : unique in a frame (a scene: the object's name, ``name/material`` for one of its
        materials' own looks).
    casts_shadows, receives_shadows : whether the meshes are drawn into the shadow maps, and
        whether their x takes the visibility.

    Examples
    --------
    >>> import numpy as np
    >>> from tonekit.renderer import Mesh, Look
    >>> tri = Mesh(positions=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], normals=[[0, 0, 1]] * 3,
    ...            indices=[[0, 1, 2]])
    >>> Drawable((tri,), np.ones((4, 8, 4), np.float32), Look(), name="tri").bounds.shape
    (2, 3)
    """

    meshes: tuple
    tone: object
    look: Look
    object: int = 0
    name: str = "model"
    casts_shadows: bool = True
    receives_shadows: bool = True

    def __post_init__(self):
        meshes = self.meshes
        if isinstance(meshes, Mesh):
            meshes = (meshes,)
        if not isinstance(meshes, Sequence) or not meshes:
            raise RendererError(f"drawable {self.name!r}: meshes must be a non-empty list of Mesh")
        if not all(isinstance(m, Mesh) for m in meshes):
            raise RendererError(
                f"drawable {self.name!r}: meshes must be tonekit.renderer.Mesh objects"
            )
        object.__setattr__(self, "meshes", tuple(meshes))
        if not isinstance(self.look, Look):
            raise RendererError(
                f"drawable {self.name!r}: look must be a tonekit.renderer.Look, got "
                f"{type(self.look).__name__}"
            )
        if isinstance(self.object, bool) or not isinstance(self.object, int | np.integer):
            raise RendererError(
                f"drawable {self.name!r}: object must be an int, got {self.object!r}"
            )
        if not isinstance(self.name, str) or not self.name:
            raise RendererError(f"drawable name must be a non-empty string, got {self.name!r}")
        for flag in ("casts_shadows", "receives_shadows"):
            if not isinstance(getattr(self, flag), bool):
                raise RendererError(f"drawable {self.name!r}: {flag} must be true or false")

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64 world bounds of the meshes."""
        return model_bounds(list(self.meshes)).astype(np.float64)


def batches(drawables: Sequence[Drawable]) -> list[list[Drawable]]:
    """Drawables grouped into batches, in first-appearance order: those with an equal look,
    the same tone texture object and the same ``receives_shadows`` are drawn together
    (one program setup and one set of uniforms; each mesh its own material and object
    index). A look whose shape abstraction reads its object's own bounds (sphere,
    ellipsoid) is never batched.

    Examples
    --------
    >>> import numpy as np
    >>> from tonekit.renderer import Mesh, Look
    >>> tri = Mesh(positions=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], normals=[[0, 0, 1]] * 3,
    ...            indices=[[0, 1, 2]])
    >>> tone = np.ones((4, 8, 4), np.float32)
    >>> ds = [Drawable((tri,), tone, Look(), name=n) for n in "abc"]
    >>> [[d.name for d in b] for b in batches(ds)]
    [['a', 'b', 'c']]
    """
    out: list[list[Drawable]] = []
    for d in drawables:
        home = None
        if d.look.shape not in _OWN_BOUNDS_SHAPES:
            home = next(
                (
                    b
                    for b in out
                    if b[0].tone is d.tone
                    and b[0].receives_shadows == d.receives_shadows
                    and b[0].look.shape not in _OWN_BOUNDS_SHAPES
                    and b[0].look == d.look
                ),
                None,
            )
        if home is None:
            out.append([d])
        else:
            home.append(d)
    return out
