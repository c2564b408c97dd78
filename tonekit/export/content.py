"""What an export holds, whatever it was made from: the parts of a frame, its objects, its view.

An export is made from a preset on a model (:class:`tonekit.scene.Scene`: one part,
``model``, on one object) or from a scene file (:class:`tonekit.scenes.LoadedScene`:
several objects, each drawn by the part of its look). :func:`content_of` turns either into
:class:`Content`, which the writers read:

- **parts** (:class:`Part`): the plan's parts, as tonekit's renderer draws them
  (:func:`tonekit.renderer.drawable.batches`: objects with an equal look and one tone texture are
  one part, drawn by one program); each with its look, preset, tone texture and a file-safe ``stem``
  for its programs' and textures' files;
- **objects** (:class:`ExportObject`): the glTF nodes of ``model.glb``, each with its
  transform (the scene's ``translate``, ``rotate_deg``, ``scale``) and its meshes in model
  space, each mesh tagged with the part that draws it;
- the **plan** (:mod:`tonekit.renderer.plan`): :func:`tonekit.renderer.plan.render_plan` of the one
  look, or :func:`tonekit.renderer.plan.scene_plan` of the parts with the scene's shadow slots, with
  the export switches, without the AOV read-back; the camera, the first frame's lights, the time,
  the size and the bounds its rules read.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from tonekit.renderer import model_bounds
from tonekit.renderer import plan as _plan
from tonekit.renderer.drawable import batches
from tonekit.scenes import LoadedScene

from .tone import tone_shape

#: The part of a one-look export (the plan's object ``model``).
MODEL_PART = "model"
_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]")


@dataclass(frozen=True)
class Part:
    """One look on its meshes: the plan's part ``name`` (the draws' geometry).

    Attributes
    ----------
    name : the part's name in the plan (a scene: its first object's drawable name,
        ``object`` or ``object/material``).
    stem : a file-safe name for its files (programs ``look.<stem>``, ``tone.<stem>.png``);
        ``""`` for the one part of a one-look export (``look``, ``tone.png``).
    look, preset, texture : its Look, the preset it comes from, its tone texture or art map.
    tone_input : the plan input its programs sample as the tone (``tone``, ``tone.<name>``).
    tone_stem : the stem of its tone files (parts sharing one texture share them).
    objects : the indices of the objects it draws.
    key : where its look is written, for errors (``look``, ``objects[1].look``,
        ``objects[0].materials.Body.look``).
    receives_shadows : its x takes the shadow maps' visibility.
    """

    name: str
    stem: str
    look: Any
    preset: Any
    texture: Any
    tone_input: str
    tone_stem: str
    objects: tuple[int, ...]
    key: str
    receives_shadows: bool = True


@dataclass(frozen=True)
class ExportObject:
    """A node of ``model.glb``: ``index`` and ``name`` (a scene's ``[[objects]]`` entry; the
    one object of a one-look export is ``model``), its (4, 4) model -> world ``transform``,
    its meshes in model space with the part that draws each (``(Mesh, part name)``)."""

    index: int
    name: str
    transform: np.ndarray
    meshes: tuple[tuple[Any, str], ...]
    casts_shadows: bool = True
    receives_shadows: bool = True


@dataclass(frozen=True)
class Content:
    """Everything an export writes (see the module docstring).

    ``kind`` is ``"look"`` (a preset on a model) or ``"scene"`` (a scene file); ``name``
    the preset's name or the scene file's stem; ``source`` the model or the scene file;
    ``part_bounds`` the world bounds of each part's meshes (what a rule called on the part
    reads); ``frame`` the :class:`tonekit.renderer.plan.FrameSettings` of the frame; ``lights`` the
    first frame's (:class:`tonekit.renderer.Light`, shadows included).
    """

    kind: str
    name: str
    summary: str
    source: str
    parts: tuple[Part, ...]
    objects: tuple[ExportObject, ...]
    plan: _plan.Plan
    camera: Any
    lights: tuple
    bounds: np.ndarray
    part_bounds: dict
    size: tuple[int, int]
    time: float
    frame: _plan.FrameSettings
    preset: Any = None  # a one-look export's preset

    def part(self, name: str) -> Part:
        return next(p for p in self.parts if p.name == name)

    @property
    def meshes(self) -> list:
        """Every mesh in world space, in drawing order."""
        return [m.transformed(o.transform) for o in self.objects for m, _ in o.meshes]

    def context(self) -> _plan.FrameContext:
        """The frame context of the exported frame."""
        return _plan.FrameContext(self.camera, self.bounds, self.lights, self.time, self.size)

    def rule_values(self) -> dict:
        """Every rule call of the plan evaluated for the exported frame."""
        objects = self.part_bounds if self.kind == "scene" else None
        return _plan.evaluate_rules(self.plan, self.context(), objects)


def file_stem(name: str, taken: set[str]) -> str:
    """A file-safe, unused stem for ``name`` (added to ``taken``).

    >>> taken = set()
    >>> file_stem("spot/Body Paint", taken), file_stem("spot/Body:Paint", taken)
    ('spot_Body_Paint', 'spot_Body_Paint_2')
    """
    base = _UNSAFE.sub("_", name) or "part"
    stem, n = base, 2
    while stem in taken:
        stem, n = f"{base}_{n}", n + 1
    taken.add(stem)
    return stem


def content_of(scene) -> Content:
    """The :class:`Content` of a :class:`tonekit.scene.Scene` or a
    :class:`tonekit.scenes.LoadedScene`."""
    if isinstance(scene, LoadedScene):
        return _scene_content(scene)
    return _look_content(scene)


def _look_content(scene) -> Content:
    s = scene.settings
    part = Part(
        MODEL_PART,
        "",
        s.look,
        scene.preset,
        s.texture,
        "tone",
        "",
        (0,),
        "look",
    )
    obj = ExportObject(0, MODEL_PART, np.eye(4), tuple((m, MODEL_PART) for m in scene.meshes))
    plan = _plan.render_plan(s.look, tone_shape(s.texture), aovs=False, export=True)
    return Content(
        kind="look",
        name=scene.preset.name,
        summary=scene.preset.summary or "",
        source=str(scene.model),
        parts=(part,),
        objects=(obj,),
        plan=plan,
        camera=scene.camera,
        lights=tuple(s.lights[0]),
        bounds=np.asarray(scene.bounds, dtype=np.float64),
        part_bounds={MODEL_PART: np.asarray(scene.bounds, dtype=np.float64)},
        size=tuple(scene.size),
        time=float(scene.time),
        frame=_plan.FrameSettings.of_look(s.look),
        preset=scene.preset,
    )


def _part_key(loaded, drawable) -> str:
    """Where a drawable's look is written in the scene file."""
    obj = loaded.objects[drawable.object]
    own = next(p for p in obj.parts if p.name == drawable.name)
    base = f"objects[{obj.spec.index}]"
    return f"{base}.look" if own.material is None else f"{base}.materials.{own.material}.look"


def _scene_content(loaded) -> Content:
    """A scene's parts as tonekit's renderer draws it: its drawables in batches."""
    lights = tuple(loaded.lights(0))
    frame = loaded.frame
    groups = batches(list(loaded.drawables))
    taken: set[str] = set()
    tone_stems: dict[int, str] = {}
    parts, plan_parts, part_of, part_bounds = [], [], {}, {}
    for group in groups:
        first = group[0]
        stem = file_stem(first.name, taken)
        tone_stem = tone_stems.setdefault(id(first.tone), stem)
        obj_part = next(p for p in loaded.objects[first.object].parts if p.name == first.name)
        part = Part(
            first.name,
            stem,
            first.look,
            obj_part.preset,
            first.tone,
            f"tone.{first.name}",
            tone_stem,
            tuple(dict.fromkeys(d.object for d in group)),
            _part_key(loaded, first),
            first.receives_shadows,
        )
        parts.append(part)
        plan_parts.append(
            _plan.PlanPart(first.name, first.look, tone_shape(first.tone), first.receives_shadows)
        )
        for d in group:
            part_of[d.name] = first.name
        part_bounds[first.name] = model_bounds([m for d in group for m in d.meshes]).astype(
            np.float64
        )
    # the scene's own map side (automatic: from its [render] size, as tonekit render's)
    slots = _plan.shadow_slots(lights, frame.shadow_map_side(loaded.size))
    plan = _plan.scene_plan(plan_parts, frame, aovs=False, export=True, shadows=slots)
    objects = []
    for obj in loaded.objects:
        meshes = []
        for p in obj.parts:
            meshes += [(m, part_of[p.name]) for m in p.model_meshes]
        order = {id(m): i for i, m in enumerate(obj.model_meshes)}
        meshes.sort(key=lambda item: order[id(item[0])])  # the model's own mesh order
        spec = obj.spec
        objects.append(
            ExportObject(
                spec.index,
                spec.name,
                np.asarray(obj.transform, dtype=np.float64),
                tuple(meshes),
                spec.casts_shadows,
                spec.receives_shadows,
            )
        )
    path = loaded.spec.path
    return Content(
        kind="scene",
        name=path.stem if path is not None else "scene",
        summary=loaded.spec.summary,
        source=str(path) if path is not None else "scene",
        parts=tuple(parts),
        objects=tuple(objects),
        plan=plan,
        camera=loaded.camera,
        lights=lights,
        bounds=np.asarray(loaded.bounds, dtype=np.float64),
        part_bounds=part_bounds,
        size=tuple(loaded.size),
        time=float(loaded.frame_time(0)),
        frame=frame,
    )
