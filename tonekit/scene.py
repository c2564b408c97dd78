"""A preset on a model, seen by a camera: everything a render or an export needs.

``tonekit render`` and ``tonekit export`` (and the studio) build their scene here, so the
model loading, the default framing and the camera options mean the same in each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from tonekit import budget
from tonekit.camera_options import CAMERA_OPTION, CameraOptionError
from tonekit.renderer.camera import Camera
from tonekit.renderer.errors import RendererError
from tonekit.renderer.mesh import model_bounds
from tonekit.renderer.models import builtin_view, load_model
from tonekit.renderer.rules import clip_planes

__all__ = ["CameraOptionError", "Scene", "frame_camera", "load_scene", "render_scene"]


@dataclass(frozen=True)
class Scene:
    """A resolved scene.

    Attributes
    ----------
    preset : tonekit.presets.Preset, with every override applied.
    model : str, the model as given (a file or ``builtin:NAME``).
    meshes : list of tonekit.renderer.Mesh, after the preset's up axis and crease splitting: the
        normals tonekit shades with.
    bounds : (2, 3) float64 model bounds.
    camera : tonekit.renderer.Camera.
    size : (width, height) in pixels.
    settings : tonekit.presets.RenderSettings (texture, look, per-frame lights and times).
    time : float, the tone texture's time (in texture frames) of the scene's frame: the
        preset's first frame, plus the ``time`` given to :func:`load_scene`.
    """

    preset: Any
    model: str
    meshes: list
    bounds: np.ndarray
    camera: Any
    size: tuple[int, int]
    settings: Any
    time: float = 0.0


def frame_camera(
    bounds: np.ndarray,
    size: tuple[int, int],
    *,
    eye=None,
    target=None,
    up=None,
    fov: float | None = None,
    near: float | None = None,
    far: float | None = None,
    view=None,
):
    """The camera of a render: ``eye`` (with ``target``, default the bounds centre), or the
    model framed from ``view`` (a direction from the model toward the camera); ``near`` /
    ``far`` default to planes that hold the whole model (with ``eye``: the rule
    :func:`tonekit.renderer.rules.clip_planes`, which the exports evaluate for a ``scene.json``
    camera without them).

    Raises
    ------
    CameraOptionError
        ``target`` without ``eye``, ``eye`` with ``view``, or a degenerate camera.
    """
    w, h = size
    fov = CAMERA_OPTION["fov"].default if fov is None else fov
    up = up or CAMERA_OPTION["up"].default
    if eye is not None and view is not None:
        raise CameraOptionError("give --eye or --view, not both")
    try:
        if eye is None:
            if target is not None:
                raise CameraOptionError(
                    "a camera target needs --eye (without --eye the model is framed)"
                )
            cam = Camera.frame(
                bounds,
                **({"direction": view} if view is not None else {}),
                fov=fov,
                up=up,
                aspect=w / h,
            )
            if near is None and far is None:
                return cam
            return Camera(
                eye=cam.eye,
                target=cam.target,
                up=cam.up,
                fov=cam.fov,
                near=near if near is not None else cam.near,
                far=far if far is not None else cam.far,
            )
        tgt = target if target is not None else tuple(bounds.mean(axis=0))
        auto_near, auto_far = clip_planes(eye, tgt, bounds)  # the exports' rule too
        return Camera(
            eye=eye,
            target=tgt,
            up=up,
            fov=fov,
            near=near if near is not None else auto_near,
            far=far if far is not None else auto_far,
        )
    except RendererError as exc:
        raise CameraOptionError(f"--eye/--target/--up/--fov/--near/--far: {exc}") from None


def load_scene(
    preset,
    *,
    model: str | None = None,
    size=(512, 512),
    camera=None,
    time: float = 0.0,
    model_root=None,
    max_memory: int | str | None = None,
    **view,
) -> Scene:
    """The scene of ``preset`` (a :class:`~tonekit.presets.Preset`, overrides applied) on
    ``model`` (default the preset's), framed as :func:`frame_camera` does with the camera
    options in ``view`` (``eye``, ``target``, ``up``, ``fov``, ``near``, ``far``, ``view``),
    or seen by ``camera`` (a :class:`tonekit.renderer.Camera`). A built-in model is seen from its
    front unless ``eye`` or ``view`` is given. ``time`` offsets an animated texture (in
    texture frames, as ``render --time``). A model file whose buffers would not fit the
    memory budget (``max_memory``, else :func:`tonekit.budget.max_memory`'s rule) is
    refused before it is parsed. ``model_root`` confines the model's files (its MTL,
    textures, glTF buffers) to a folder (``load_model(root=...)``; the studio's workspace).

    Examples
    --------
    >>> from tonekit.presets import load_preset
    >>> s = load_scene(load_preset("classic_toon"), size=(64, 48))
    >>> s.size, s.settings.look.x_source
    ((64, 48), 'lambert')
    """
    model = model or preset.model
    options = {k: v for k, v in preset.model_options().items() if v is not None}

    def check(nbytes: int, what: str) -> None:
        budget.check_memory(nbytes, what=what, limit=max_memory)

    meshes = load_model(model, check_memory=check, root=model_root, **options)
    bounds = model_bounds(meshes).astype(np.float64)
    size = (int(size[0]), int(size[1]))
    if camera is None:
        if view.get("view") is None and view.get("eye") is None:
            view["view"] = builtin_view(model)  # e.g. Spot from its front, not its back
        camera = frame_camera(bounds, size, **view)
    settings = preset.render_settings(camera=camera, bounds=bounds)
    time = settings.times[0] + float(time)
    return Scene(preset, str(model), meshes, bounds, camera, size, settings, time)


def render_scene(renderer, scene: Scene, *, aovs: bool = False):
    """tonekit's render of the scene's frame (its first frame's lights, at ``scene.time``)
    with ``renderer`` (a :class:`tonekit.renderer.Renderer` of ``scene.size``): a ``Frame``."""
    s = scene.settings
    return renderer.render(
        scene.meshes,
        s.texture,
        camera=scene.camera,
        lights=list(s.lights[0]),
        look=s.look,
        time=scene.time,
        aovs=aovs,
    )
