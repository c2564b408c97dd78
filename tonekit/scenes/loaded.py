"""A scene with its models and textures loaded: what a render (or an export) of it draws.

:func:`load_scene` loads each model once (objects that name the same model with the same
up axis and creases share its meshes), places each object's copy in the world with its
transform, makes each distinct tone texture once, and turns every object into
:class:`tonekit.renderer.Drawable` items: one for the object's own look, one for each material of
its model that the scene gives a look of its own. Objects drawn with an equal look and
texture share one texture, so the renderer batches them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tonekit import budget
from tonekit.core.params import unknown
from tonekit.errors import TonekitError
from tonekit.renderer import Drawable, load_model, model_bounds
from tonekit.renderer.models import ModelError, ModelPathError
from tonekit.scene import CameraOptionError, frame_camera

from .errors import OutsideRootError, SceneError

if TYPE_CHECKING:  # annotations only: the scene file's own load() imports this module
    from .scenefile import SceneFile, SceneObject


@dataclass(frozen=True)
class ObjectPart:
    """Meshes of one object drawn with one look: the object's own (``material`` None) or
    one material's. ``meshes`` are world space; ``model_meshes`` the same meshes in the
    object's model space (what an export writes with the object's transform)."""

    name: str
    material: str | None
    preset: object  # tonekit.presets.Preset
    look: object  # tonekit.renderer.Look
    texture: object  # the tone texture or art map
    meshes: tuple
    model_meshes: tuple


@dataclass(frozen=True)
class LoadedObject:
    """An object of the scene with its model loaded: ``model_meshes`` (model space, after
    its up axis and creases), ``meshes`` (world space), ``transform`` (4, 4), world
    ``bounds``, and its ``parts`` (:class:`ObjectPart`)."""

    spec: SceneObject
    model_meshes: tuple
    meshes: tuple
    transform: np.ndarray
    bounds: np.ndarray
    parts: tuple[ObjectPart, ...]


@dataclass
class LoadedScene:
    """A scene ready to draw.

    Attributes
    ----------
    spec : the :class:`~tonekit.scenes.SceneFile`.
    objects : tuple of :class:`LoadedObject`, in ``[[objects]]`` order.
    drawables : tuple of :class:`tonekit.renderer.Drawable`, in drawing order.
    bounds : (2, 3) world bounds of every object.
    camera : tonekit.renderer.Camera of the frames.
    size : (width, height).
    frame : :class:`tonekit.renderer.FrameSettings` (background, samples, outline, shadow map size).
    time : offset added to every frame's tone-texture time (``render --time``).
    """

    spec: SceneFile
    objects: tuple[LoadedObject, ...]
    drawables: tuple
    bounds: np.ndarray
    camera: object
    size: tuple[int, int]
    frame: object
    time: float = 0.0
    textures: dict = field(default_factory=dict, repr=False)

    @property
    def frames(self) -> int:
        return self.spec.frames

    def lights(self, frame: int = 0) -> list:
        """The renderer lights of ``frame`` (placed with the scene's camera and bounds)."""
        return self.spec.lights(frame, camera=self.camera, bounds=self.bounds)

    def frame_time(self, frame: int = 0) -> float:
        """The tone-texture time of ``frame``."""
        return self.spec.time(frame) + self.time

    def render(self, renderer, frame: int = 0, *, aovs: bool = False):
        """Frame ``frame`` rendered with ``renderer`` (a :class:`tonekit.renderer.Renderer` of
        :attr:`size`): a :class:`tonekit.renderer.Frame`."""
        return renderer.render_scene(
            list(self.drawables),
            camera=self.camera,
            lights=self.lights(frame),
            time=self.frame_time(frame),
            aovs=aovs,
            frame=self.frame,
        )


def _world(meshes, transform: np.ndarray) -> list:
    """``meshes`` moved into the world (:meth:`tonekit.renderer.Mesh.transformed`)."""
    return [m.transformed(transform) for m in meshes]


class _Textures:
    """Tone textures by recipe: presets (and materials) with one recipe share one texture,
    so that their objects can be drawn as one batch."""

    def __init__(self, max_memory):
        self.max_memory = max_memory
        self.made: dict[str, object] = {}

    def get(self, preset, where: str):
        key = json.dumps(
            [dict(_plain(preset.texture)), preset.look().pattern_space != "tone"],
            sort_keys=True,
            default=str,
        )
        if key not in self.made:
            try:
                self.made[key] = preset.make_texture(max_memory=self.max_memory)
            except TonekitError as exc:
                raise SceneError(f"{where}: {exc}") from None
        return self.made[key]


def _plain(value):
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _check_materials(obj: SceneObject, meshes, where: str) -> None:
    names = sorted({m.material for m in meshes if m.material})
    for mat in obj.materials:
        if mat.name not in names:
            key = f"objects[{obj.index}].materials.{mat.name}"
            raise SceneError(
                f"{where}: {key}: "
                + unknown("material", mat.name, names, owner=f"in model {obj.model!r}"),
                key=key,
            )


def load_scene(
    spec: SceneFile,
    *,
    size=None,
    camera=None,
    time: float = 0.0,
    max_memory: int | str | None = None,
    **view,
) -> LoadedScene:
    """Load ``spec``'s models and textures: a :class:`LoadedScene`.

    ``size`` (width, height) replaces ``[render] size``; ``camera`` (a tonekit.renderer.Camera)
    the scene's, or ``view`` (``eye``, ``target``, ``up``, ``fov``, ``near``, ``far``,
    ``view``: :func:`tonekit.scene.frame_camera`'s options) replace its ``[camera]`` keys;
    ``time`` is added to every frame's tone-texture time. A model file or a texture that
    would not fit the memory budget (``max_memory``, else :func:`tonekit.budget.max_memory`)
    is refused before it is read.
    """
    where = spec.where

    def check(nbytes: int, what: str) -> None:
        budget.check_memory(nbytes, what=what, limit=max_memory)

    models: dict[tuple, tuple] = {}
    textures = _Textures(max_memory)
    loaded: list[LoadedObject] = []
    drawables = []
    for obj in spec.objects:
        key = (obj.model, obj.up_axis, obj.crease)
        if key not in models:
            try:
                models[key] = tuple(
                    load_model(obj.model, check_memory=check, root=spec.root, **obj.model_options())
                )
            except ModelPathError as exc:  # a file the model names outside the scene's root
                at = f"objects[{obj.index}].model"
                raise OutsideRootError(
                    f"{where}: {at}: {exc}", key=at, path=str(exc.path), resolved=exc.path
                ) from None
            except ModelError as exc:
                raise SceneError(
                    f"{where}: objects[{obj.index}].model: {exc}", key=f"objects[{obj.index}].model"
                ) from None
        model_meshes = models[key]
        _check_materials(obj, model_meshes, where)
        transform = obj.transform
        world = _world(model_meshes, transform)
        by_material = {m.name: m for m in obj.materials}
        groups: dict[str | None, list[int]] = {}
        for i, m in enumerate(model_meshes):
            groups.setdefault(m.material if m.material in by_material else None, []).append(i)
        parts = []
        for material in [None, *(m.name for m in obj.materials)]:
            if material not in groups:
                continue
            preset = obj.preset if material is None else by_material[material].preset
            owner = f"objects[{obj.index}]" + ("" if material is None else f".materials.{material}")
            texture = textures.get(preset, f"{where}: {owner}.preset")
            name = obj.name if material is None else f"{obj.name}/{material}"
            idx = groups[material]
            part = ObjectPart(
                name,
                material,
                preset,
                preset.look(),
                texture,
                tuple(world[i] for i in idx),
                tuple(model_meshes[i] for i in idx),
            )
            parts.append(part)
            drawables.append(
                Drawable(
                    part.meshes,
                    texture,
                    part.look,
                    object=obj.index,
                    name=name,
                    casts_shadows=obj.casts_shadows,
                    receives_shadows=obj.receives_shadows,
                )
            )
        loaded.append(
            LoadedObject(
                obj,
                model_meshes,
                tuple(world),
                transform,
                model_bounds(world).astype(np.float64),
                tuple(parts),
            )
        )
    bounds = model_bounds([m for o in loaded for m in o.meshes]).astype(np.float64)
    size = spec.render.size if size is None else (int(size[0]), int(size[1]))
    if camera is None:
        c = spec.camera or {}
        if c.get("target") is not None and c.get("eye") is None and not view.get("eye"):
            raise SceneError(
                f"{where}: camera.target: needs camera.eye (without an eye every "
                "object is framed, seen from camera.view)",
                key="camera.target",
            )
        options = _camera_options(spec, view)
        try:
            camera = frame_camera(bounds, size, **options)
        except CameraOptionError as exc:
            raise SceneError(f"{where}: camera: {exc}", key="camera") from None
    return LoadedScene(
        spec,
        tuple(loaded),
        tuple(drawables),
        bounds,
        camera,
        size,
        spec.render.frame_settings(),
        float(time),
        textures.made,
    )


def _camera_options(spec: SceneFile, view: dict) -> dict:
    """:func:`tonekit.scene.frame_camera`'s options: the scene's ``[camera]``, with the
    given ones (a command's camera options) in their place. A given eye or view replaces
    the scene's whole placement (its eye, target and view)."""
    c = dict(spec.camera or {})
    options = {
        "eye": c.get("eye"),
        "target": c.get("target"),
        "up": c.get("up"),
        "fov": c.get("fov_y_deg"),
        "near": c.get("near"),
        "far": c.get("far"),
        "view": c.get("view"),
    }
    given = {k: v for k, v in view.items() if v is not None}
    if "eye" in given or "view" in given:
        options.update(eye=None, target=None, view=None)
    options.update(given)
    if options["eye"] is not None:
        options["view"] = None
    return options
