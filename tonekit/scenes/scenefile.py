"""A validated scene file: its objects (model, preset and look, transform), lights, camera,
render settings and animation.

:func:`load_scene_file` reads a file, :meth:`SceneFile.from_text` / :meth:`SceneFile.from_data`
check text or parsed data. Every value is checked when the file is read, by the schema
(:data:`tonekit.scenes.schema.SCENE_SCHEMA`), the presets it names (their own schema) and
the Look table (each object's ``look`` overrides); every error is a
:class:`~tonekit.scenes.SceneError` naming the file and the key by its table path
(``objects[1].look.alpha``). Every path the file names goes through
:func:`tonekit.scenes.resolve_path` with the ``root`` the caller confines reads to.
Loading the models and textures is :meth:`SceneFile.load`'s (:mod:`tonekit.scenes.loaded`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from tonekit import tomlfile
from tonekit.core.frozen import freeze, thaw
from tonekit.presets import Preset, PresetError, drop_none, load_preset, preset_names
from tonekit.presets._lights import world_lights
from tonekit.presets._preset_schema import DEFAULT_LIGHTS
from tonekit.presets.preset import _check_light
from tonekit.renderer import FrameSettings, Light
from tonekit.schema import check_table, unknown

from .errors import SceneError
from .loaded import load_scene
from .paths import resolve_path
from .schema import MATERIAL_KEYS, SCENE_SCHEMA

#: An object's name: a drawable's, a material's part is ``name/material``.
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
#: Names the render plan gives a meaning to (``tonekit.renderer.plan.RESERVED_GEOMETRY``).
_RESERVED = frozenset({"fullscreen", "casters", "scene", "model"})


def euler_xyz(degrees) -> np.ndarray:
    """(3, 3) rotation of XYZ Euler angles in degrees: about x first, then about the world
    y, then the world z: ``Rz @ Ry @ Rx`` (Blender's "XYZ Euler").

    >>> np.round(euler_xyz((0, 90, 0)) @ [1.0, 0, 0], 6).tolist()
    [0.0, 0.0, -1.0]
    """
    ax, ay, az = (math.radians(float(a)) for a in degrees)
    cx, sx, cy, sy, cz, sz = (
        math.cos(ax),
        math.sin(ax),
        math.cos(ay),
        math.sin(ay),
        math.cos(az),
        math.sin(az),
    )
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


@dataclass(frozen=True)
class MaterialLook:
    """The look of one material of an object's model: ``preset`` with its ``look`` overrides
    applied (``Preset``)."""

    name: str
    preset: Preset


@dataclass(frozen=True)
class SceneObject:
    """One ``[[objects]]`` entry, validated.

    Attributes
    ----------
    index : its position in ``[[objects]]`` (the AOV ``object``).
    name : unique in the scene.
    model : ``builtin:NAME`` or the model file, resolved.
    preset : its look, texture and settings (``tonekit.presets.Preset``, its ``look``
        overrides applied; the preset's own model is not used).
    translate, rotate_deg, scale : its transform (:attr:`transform`).
    up_axis, crease : how its model file is read.
    casts_shadows, receives_shadows : whether it casts shadows and takes them.
    materials : looks of materials of its model by name (:class:`MaterialLook`).
    """

    index: int
    name: str
    model: str
    preset: Preset
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotate_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: float = 1.0
    up_axis: str = "y"
    crease: float | None = None
    casts_shadows: bool = True
    receives_shadows: bool = True
    materials: tuple[MaterialLook, ...] = ()

    @property
    def transform(self) -> np.ndarray:
        """(4, 4) model -> world matrix: scale, then rotate (:func:`euler_xyz`), then
        translate (``T @ R @ S``)."""
        m = np.eye(4)
        m[:3, :3] = euler_xyz(self.rotate_deg) * self.scale
        m[:3, 3] = self.translate
        return m

    def model_options(self) -> dict:
        """Keyword arguments of :func:`tonekit.renderer.load_model` for this object's model."""
        return {"up_axis": self.up_axis, "crease_angle": self.crease}


@dataclass(frozen=True)
class SceneRender:
    """The ``[render]`` table: ``size`` (width, height), ``background`` (sRGB straight
    RGBA), ``samples``, ``time`` (tone-texture time of frame 0), ``outline`` (a table of the
    Look's outline fields, or None), ``shadow_map_size`` (None: automatic, see
    :func:`tonekit.renderer.plan.auto_shadow_map_size`)."""

    size: tuple[int, int] = (512, 512)
    background: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    samples: int = 4
    time: float = 0.0
    outline: Mapping | None = None
    shadow_map_size: int | None = None

    def frame_settings(self):
        """The :class:`tonekit.renderer.FrameSettings` of a frame of the scene."""
        outline = dict(self.outline) if self.outline is not None else None
        return FrameSettings(self.background, self.samples, outline, self.shadow_map_size)


@dataclass(frozen=True)
class SceneFile:
    """A validated scene. Build with :func:`load_scene_file`, :meth:`from_text` or
    :meth:`from_data`; :meth:`load` loads its models and textures.

    Attributes
    ----------
    path : the file, or None for a scene made from text (its paths are then relative to
        the working directory, or to ``base``).
    root : the folder every path it names must resolve in, or None.
    summary, description : the ``[scene]`` table.
    camera : the validated ``[camera]`` table, or None (every object framed).
    objects : tuple of :class:`SceneObject`.
    light_specs : the validated ``[[lights]]`` (a preset's light keys, plus ``shadows`` and
        ``shadow_softness``); the default key light when the file has none.
    render : :class:`SceneRender`.
    animation : the validated ``[animation]`` (a preset's: frames, fps, time, lights).
    raw : the parsed data (what :meth:`from_data` was given), read-only.

    Examples
    --------
    >>> text = '''
    ... [[objects]]
    ... name = "ball"
    ... model = "builtin:sphere"
    ... preset = "classic_toon"
    ... translate = [0.0, 1.0, 0.0]
    ... '''
    >>> scene = SceneFile.from_text(text)
    >>> scene.objects[0].preset.name, float(scene.objects[0].transform[1, 3])
    ('classic_toon', 1.0)
    """

    path: Path | None
    root: Path | None
    summary: str
    description: str
    camera: Mapping[str, Any] | None
    objects: tuple[SceneObject, ...]
    light_specs: tuple[Mapping[str, Any], ...]
    render: SceneRender
    animation: Mapping[str, Any]
    raw: Mapping[str, Any] = field(repr=False, compare=False)
    base: Path = field(repr=False, default=Path("."))

    # ------------------------------------------------------------------ building
    @classmethod
    def from_text(
        cls,
        text: str,
        *,
        path: Path | str | None = None,
        root: Path | str | None = None,
        base: Path | str | None = None,
    ) -> SceneFile:
        """Parse and check TOML text; ``path`` (the file it came from) locates what it names
        (else ``base``, else the working directory), ``root`` confines it."""
        where = str(path) if path is not None else "scene"
        data = tomlfile.loads(text, where=where, error=SceneError)
        return cls.from_data(data, path=path, root=root, base=base)

    @classmethod
    def from_data(
        cls,
        data: Mapping,
        *,
        path: Path | str | None = None,
        root: Path | str | None = None,
        base: Path | str | None = None,
    ) -> SceneFile:
        """Check parsed data (a TOML table, as :meth:`to_data` gives it)."""
        path = Path(path) if path is not None else None
        root = Path(root).resolve() if root is not None else None
        if path is not None:
            folder = path.resolve().parent
        else:
            folder = Path(base).resolve() if base is not None else Path.cwd()
        where = str(path) if path is not None else "scene"
        v = check_table(data, SCENE_SCHEMA, where, error=SceneError)
        if not v["objects"]:
            raise SceneError(f"{where}: objects: a scene needs at least one object", key="objects")
        ctx = _Context(where, folder, root)
        objects = tuple(_object(ctx, i, spec) for i, spec in enumerate(v["objects"]))
        names = [o.name for o in objects]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise SceneError(
                    f"{where}: objects[{i}].name: {name!r} is the name of objects"
                    f"[{names.index(name)}] too; names are unique",
                    key=f"objects[{i}].name",
                )
        lights = _lights(ctx, v["lights"])
        r = v["render"]
        render = SceneRender(
            size=(int(r["size"][0]), int(r["size"][1])),
            background=tuple(r["background"]),
            samples=r["samples"],
            time=float(r["time"]),
            outline=freeze(r["outline"]) if r["outline"] is not None else None,
            shadow_map_size=r["shadow_map_size"],
        )
        try:
            render.frame_settings()
        except ValueError as exc:  # the renderer's own checks of the frame's settings
            raise SceneError(f"{where}: render: {exc}", key="render") from None
        anim = dict(v["animation"])
        scene = v["scene"]
        return cls(
            path=path,
            root=root,
            summary=scene["summary"],
            description=scene["description"],
            camera=freeze(v["camera"]) if v["camera"] is not None else None,
            objects=objects,
            light_specs=lights,
            render=render,
            animation=freeze(anim),
            raw=freeze(data),
            base=folder,
        )

    def __reduce__(self):
        # Picklable (worker processes): rebuilt from its data, checked again there.
        return (_rebuild, (thaw(self.raw), self.path, self.root, self.base))

    def override(self, changes: Mapping[str, Any]) -> SceneFile:
        """A copy with values replaced (dotted keys: ``{"render.size": [64, 48]}``,
        ``{"objects": [...]}`` replaces the array, a number is an array's entry:
        ``{"objects.1.preset": "hatching"}``, None removes a key), checked again like a file.

        >>> scene = SceneFile.from_text('[[objects]]\\nname = "a"\\nmodel = "builtin:sphere"')
        >>> scene.override({"objects.0.preset": "hologram"}).objects[0].preset.name
        'hologram'
        """
        data = thaw(self.raw)
        for dotted, value in changes.items():
            keys = dotted.split(".")
            node = data
            for k in keys[:-1]:
                if isinstance(node, list):
                    node = node[self._entry(node, k, dotted)]
                    continue
                nxt = node.setdefault(k, {})
                if not isinstance(nxt, dict | list):
                    raise SceneError(f"{self.where}: override {dotted!r}: {k!r} is not a table")
                node = nxt
            last = keys[-1]
            if isinstance(node, list):
                i = self._entry(node, last, dotted)
                if value is None:
                    raise SceneError(f"{self.where}: override {dotted!r}: an entry is not a key")
                node[i] = thaw(value)
            elif value is None:
                node.pop(last, None)  # absent: its default
            else:
                node[last] = thaw(value)
        return SceneFile.from_data(data, path=self.path, root=self.root, base=self.base)

    def _entry(self, array: list, key: str, dotted: str) -> int:
        """The index ``key`` names in ``array`` (an override's path through an array)."""
        if not key.isdigit() or int(key) >= len(array):
            raise SceneError(
                f"{self.where}: override {dotted!r}: expected an entry 0 to {len(array) - 1} "
                f"of the array, got {key!r}"
            )
        return int(key)

    # ---------------------------------------------------------------- using
    @property
    def where(self) -> str:
        return str(self.path) if self.path is not None else "scene"

    @property
    def frames(self) -> int:
        return int(self.animation["frames"])

    def time(self, frame: int) -> float:
        """Tone-texture time of ``frame``: ``[animation] time = [first, end)`` spread over the
        frames, by default one texture frame a frame from ``[render] time``."""
        t = self.animation.get("time")
        if t is None:
            return self.render.time + float(frame)
        t0, t1 = t
        return t0 + (t1 - t0) * frame / self.frames

    def lights(self, frame: int = 0, *, camera=None, bounds=None) -> list:
        """The renderer lights of ``frame`` (camera-space lights need ``camera``; model and
        view space lights the scene's ``bounds``)."""
        if isinstance(frame, bool) or not isinstance(frame, int) or not 0 <= frame < self.frames:
            raise SceneError(f"frame: expected 0 <= frame < {self.frames}, got {frame!r}")
        try:
            placed = world_lights(
                self.light_specs,
                animation=self.animation,
                frame=frame,
                camera=camera,
                bounds=bounds,
                where=f"{self.where}: ",
            )
        except PresetError as exc:
            raise SceneError(str(exc)) from None
        return [
            Light(
                li.kind,
                li.vector,
                li.intensity,
                shadows=spec["shadows"],
                shadow_softness=spec["shadow_softness"],
            )
            for li, spec in zip(placed, self.light_specs, strict=True)
        ]

    def to_data(self) -> dict:
        """The scene as it was given (parsed TOML data): what :meth:`from_data` takes back."""
        return thaw(self.raw)

    def to_toml(self) -> str:
        """The scene as TOML text (:meth:`to_data`'s; loads back to an equal scene)."""

        return tomli_w.dumps(drop_none(self.to_data()), multiline_strings=True)

    def load(self, **options):
        """The scene with its models and textures loaded: :class:`tonekit.scenes.LoadedScene`
        (see :func:`tonekit.scenes.load_scene` for the options)."""
        return load_scene(self, **options)


def _rebuild(data: dict, path, root, base) -> SceneFile:
    return SceneFile.from_data(data, path=path, root=root, base=base)


@dataclass(frozen=True)
class _Context:
    where: str
    folder: Path
    root: Path | None


def _preset(ctx: _Context, ref: str, key: str) -> Preset:
    """A shipped preset by name, or a preset file relative to the scene file; its texture
    file confined like the scene's own paths."""
    is_file = ref.endswith(".toml") or "/" in ref or "\\" in ref
    try:
        if is_file:
            path = resolve_path(ref, base=ctx.folder, root=ctx.root, key=key)
            if not path.is_file():
                raise SceneError(f"{ctx.where}: {key}: no such preset file {str(path)!r}", key=key)
            preset = load_preset(path)
        else:
            if ref not in preset_names():
                raise SceneError(
                    f"{ctx.where}: {key}: "
                    + unknown("preset", ref, preset_names())
                    + " (or a preset file: a path ending in .toml)",
                    key=key,
                )
            preset = load_preset(ref)
    except PresetError as exc:
        raise SceneError(f"{ctx.where}: {key}: {exc}", key=key) from None
    texture = preset.texture.get("file")
    if is_file and texture is not None and ctx.root is not None:  # a shipped one is tonekit's
        resolve_path(texture, base=ctx.folder, root=ctx.root, key=f"{key} (texture.file)")
    return preset


def _with_look(ctx: _Context, preset: Preset, look: Mapping, key: str) -> Preset:
    """``preset`` with ``look`` (a ``[look]`` table of overrides) applied."""
    if not look:
        return preset
    try:
        return preset.override({"look": dict(look)})
    except PresetError as exc:
        sub = getattr(exc, "key", None) or ""
        path = key + sub.removeprefix("look") if sub.startswith("look") else key
        reason = getattr(exc, "reason", str(exc))
        raise SceneError(f"{ctx.where}: {path}: {reason}", key=path, reason=reason) from None


def _object(ctx: _Context, i: int, spec: dict) -> SceneObject:
    key = f"objects[{i}]"
    name = spec["name"]
    if not _NAME.fullmatch(name) or name in _RESERVED:
        raise SceneError(
            f"{ctx.where}: {key}.name: {name!r}: expected letters, digits, '_', '.' and '-' "
            f"(starting with a letter or digit), not {', '.join(sorted(_RESERVED))}",
            key=f"{key}.name",
        )
    model = spec["model"]
    if not model.startswith("builtin:"):
        model = str(resolve_path(model, base=ctx.folder, root=ctx.root, key=f"{key}.model"))
    preset = _preset(ctx, spec["preset"], f"{key}.preset")
    preset = _with_look(ctx, preset, spec["look"], f"{key}.look")
    materials = []
    if not isinstance(spec["materials"], Mapping):
        raise SceneError(
            f"{ctx.where}: {key}.materials: expected a table of material names",
            key=f"{key}.materials",
        )
    for material, table in spec["materials"].items():
        mkey = f"{key}.materials.{material}"
        m = check_table(table, MATERIAL_KEYS, ctx.where, mkey, error=SceneError)
        base = preset if m["preset"] is None else _preset(ctx, m["preset"], f"{mkey}.preset")
        materials.append(
            MaterialLook(str(material), _with_look(ctx, base, m["look"], f"{mkey}.look"))
        )
    return SceneObject(
        index=i,
        name=name,
        model=model,
        preset=preset,
        translate=tuple(spec["translate"]),
        rotate_deg=tuple(spec["rotate_deg"]),
        scale=float(spec["scale"]),
        up_axis=spec["up_axis"],
        crease=spec["crease"],
        casts_shadows=spec["casts_shadows"],
        receives_shadows=spec["receives_shadows"],
        materials=tuple(materials),
    )


def _lights(ctx: _Context, specs) -> tuple[Mapping, ...]:
    if specs is None:
        specs = [{**light, "shadows": False, "shadow_softness": 1.0} for light in DEFAULT_LIGHTS]
    if not specs:
        raise SceneError(f"{ctx.where}: lights: at least one light is needed", key="lights")
    out = []
    for i, spec in enumerate(specs):
        try:
            out.append(freeze(_check_light(dict(spec), ctx.where, i)))
        except PresetError as exc:
            raise SceneError(str(exc), key=f"lights[{i}]") from None
    shadowed = [i for i, s in enumerate(out) if s["shadows"]]
    if len(shadowed) > 4:
        raise SceneError(
            f"{ctx.where}: lights[{shadowed[4]}].shadows: {len(shadowed)} lights cast shadows; "
            "a frame takes at most 4",
            key=f"lights[{shadowed[4]}].shadows",
        )
    return tuple(out)


def load_scene_file(path: str | Path, *, root: str | Path | None = None) -> SceneFile:
    """Read and check the scene file ``path``; ``root``: every path it names (and ``path``
    itself) must resolve inside this folder."""
    path = Path(path)
    if root is not None:
        resolve_path(path, base=Path.cwd(), root=Path(root), key="scene file")
    if not path.is_file():
        raise SceneError(f"scene file not found: {str(path)!r}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: cannot read the scene file: {exc}") from None
    return SceneFile.from_text(text, path=path, root=root)
