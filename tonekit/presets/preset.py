"""Effect presets: TOML files that say how to make a texture and shade a model.

A preset is data only. It is read with :mod:`tomllib` through tonekit's guarded loader
(:mod:`tonekit.tomlfile`; nothing in it is ever
executed), checked against :data:`~tonekit.presets._preset_schema.PRESET_SCHEMA`,
its generator parameters against the generator registry and its ``[look]`` against
the renderer's Look table. Each value is checked once, when the preset is built (or
overridden): the :class:`tonekit.renderer.Look` made then is the one every render uses. Every
problem is a :class:`PresetError` naming the file and the key by its table path.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tonekit import budget, generators, io, renderer, tomlfile
from tonekit.core.frozen import freeze, thaw
from tonekit.renderer.errors import RendererError
from tonekit.renderer.look import Look, LookError
from tonekit.schema import check_table, unknown

from ._errors import PresetError
from ._lights import light_angle, world_lights
from ._preset_schema import DEFAULT_LIGHTS, PRESET_SCHEMA

#: Formats a texture file may hold an animated (multi-frame) tone texture in.
SEQUENCE_EXTENSIONS = (".gif", ".tif", ".tiff", ".exr")

#: Folder of the presets shipped with tonekit.
DATA_DIR = Path(__file__).parent / "data"


@dataclass(frozen=True)
class RenderSettings:
    """Everything a render of a preset needs, resolved for one camera and model.

    ``lights[k]`` and ``times[k]`` are the lights and the tone-texture time of
    frame ``k``; a still preset has one frame.
    """

    texture: np.ndarray
    look: Any  # tonekit.renderer.Look
    lights: tuple[tuple[Any, ...], ...]  # per frame, tuple of tonekit.renderer.Light
    times: tuple[float, ...]
    fps: float

    @property
    def frames(self) -> int:
        return len(self.times)

    @property
    def animated(self) -> bool:
        return self.frames > 1


@dataclass(frozen=True)
class Preset:
    """A validated preset. Build with :func:`load_preset` or :meth:`Preset.from_text`.

    Attributes
    ----------
    name : file stem.
    path : the file, or None for a preset made from text.
    summary, figure, description, model, up_axis, crease : the ``[preset]`` table
        (``model`` is resolved relative to the preset file unless it is ``builtin:``).
    texture, light_specs, animation : the validated tables (read-only).
    look_spec : the look in data form (:meth:`tonekit.renderer.Look.to_data`), read-only.
    source : the TOML text.

    Examples
    --------
    >>> p = load_preset("classic_toon")
    >>> p.make_texture((8, 32), seed=0).shape
    (8, 32, 4)
    >>> p.look().x_source
    'lambert'
    """

    name: str
    path: Path | None
    summary: str
    figure: str
    description: str
    model: str
    up_axis: str
    crease: float | None
    texture: Mapping[str, Any]
    look_spec: Mapping[str, Any]
    light_specs: tuple[Mapping[str, Any], ...]
    animation: Mapping[str, Any]
    source: str = field(repr=False)
    raw: Mapping[str, Any] = field(repr=False, compare=False)
    look_obj: Any = field(repr=False, compare=False, default=None)  # the tonekit.renderer.Look

    # ---------------------------------------------------------------- building
    @classmethod
    def from_text(cls, text: str, *, name: str = "preset", path: Path | None = None) -> Preset:
        """Parse and validate TOML text (``path`` locates relative texture files)."""
        where = str(path) if path is not None else name
        data = tomlfile.loads(text, where=where, error=PresetError)
        return cls._from_data(data, name=name, path=path, source=text)

    @classmethod
    def _from_data(cls, data: dict, *, name: str, path: Path | None, source: str) -> Preset:
        where = str(path) if path is not None else name
        v = check_table(data, PRESET_SCHEMA, where, error=PresetError)
        look = _make_look(v["look"], where)
        texture = _check_texture(v["texture"], where, path, tam=look.pattern_space != "tone")
        lights = v["lights"] if v["lights"] is not None else DEFAULT_LIGHTS
        lights = tuple(_check_light(spec, where, i) for i, spec in enumerate(lights))
        if not lights:
            raise PresetError(f"{where}: lights: at least one light is needed")
        anim = v["animation"]
        if anim["time"] is None:
            anim["time"] = (0.0, float(texture["frames"]))
        meta = v["preset"]
        return cls(
            name=name,
            path=path,
            summary=meta["summary"],
            figure=meta["figure"],
            description=meta["description"],
            model=_model_path(meta["model"], path),
            up_axis=meta["up_axis"],
            crease=meta["crease"],
            texture=freeze(texture),
            look_spec=freeze(look.to_data()),
            light_specs=freeze(lights),
            animation=freeze(anim),
            source=source,
            raw=freeze(data),
            look_obj=look,
        )

    def __reduce__(self):
        # Picklable (for worker processes): rebuilt from its data, validated again there.
        return (_rebuild, (thaw(self.raw), self.name, self.path, self.source))

    def override(self, changes: Mapping[str, Any]) -> Preset:
        """A copy with values replaced, validated again like a file.

        ``changes`` maps dotted keys to values, e.g.
        ``{"look.alpha": "front", "texture.params.levels": 4, "animation.frames": 8}``.
        Nested tables are merged key by key (``{"look": {"alpha": "front"}}`` changes only
        ``look.alpha``); an empty table clears the key at its path back to its default
        (``{"look.params": {}}``: no parameters; ``{"look.outline": {}}``: no outline); an
        array (``lights``) is replaced as a whole.

        Examples
        --------
        >>> load_preset("classic_toon").override({"look.alpha": "front"}).look().alpha
        'front'
        """
        data = thaw(self.raw)
        for dotted, value in _flatten(changes):
            keys = dotted.split(".")
            node = data
            for k in keys[:-1]:
                nxt = node.setdefault(k, {})
                if not isinstance(nxt, dict):
                    raise PresetError(f"{self._where()}: override {dotted!r}: {k!r} is not a table")
                node = nxt
            if isinstance(value, Mapping) and not value:
                node.pop(keys[-1], None)  # {} clears: the key's default applies again
            else:
                node[keys[-1]] = copy.deepcopy(thaw(value))
        return Preset._from_data(data, name=self.name, path=self.path, source=self.source)

    # ---------------------------------------------------------------- using
    @property
    def animated_texture(self) -> bool:
        return self.texture["frames"] > 0

    @property
    def frames(self) -> int:
        return self.animation["frames"]

    def make_texture(
        self, shape=None, *, seed: int | None = None, max_memory: int | str | None = None
    ) -> np.ndarray:
        """The tone-detail texture: ``(H, W, 4)``, or ``(F, H, W, 4)`` when animated.

        ``shape`` = ``(height, width)`` of a generated texture (default: the preset's);
        ignored for a texture file. ``seed`` replaces the preset's seed. A generated
        texture is estimated first and refused (:class:`tonekit.budget.BudgetError`) when
        it would not fit ``max_memory`` (default: :func:`tonekit.budget.max_memory`).
        """
        t = self.texture
        if t["file"] is not None:
            if self.look_obj.pattern_space != "tone":  # a TAM file: one subimage a level
                return renderer.TonalArtMap(io.load_tam(t["file"], detail_at=t["detail_at"]))
            if t["frames"] > 0 or Path(t["file"]).suffix.lower() in SEQUENCE_EXTENSIONS:
                seq = io.load_tone_sequence(t["file"], detail_at=t["detail_at"])
                return seq if len(seq) > 1 else seq[0]  # a one-frame GIF is a still
            return io.load_tone_texture(t["file"], detail_at=t["detail_at"])
        shape = tuple(t["shape"]) if shape is None else tuple(shape)
        rng = t["seed"] if seed is None else seed
        frames = t["frames"] or None
        need, words = self.texture_need(shape)
        budget.check_memory(need, what=f"{self._where()}: {words}", limit=max_memory)
        if self.look_obj.pattern_space != "tone":  # a tonal art map with its drawn mips
            maps = generators.make_art_maps(
                t["generator"],
                shape,
                levels=t["tam_levels"],
                detail_rows=t["detail_rows"],
                rng=rng,
                **thaw(t["params"]),
            )
            return renderer.TonalArtMap(maps)
        params = thaw(t["params"])
        return generators.generate(t["generator"], shape, rng=rng, frames=frames, **params)

    def texture_need(self, shape=None) -> tuple[int, str]:
        """``(bytes, words)``: what :meth:`make_texture` of a generated texture holds (a
        tonal art map with its drawn mip chain, or the frames of a texture) and what it
        is (``"texture noise 128 x 256 x 4 float32"``); ``(0, "")`` for a texture file.
        Commands check it before they load anything else."""
        t = self.texture
        if t["file"] is not None:
            return 0, ""
        shape = tuple(t["shape"]) if shape is None else tuple(shape)
        if self.look_obj.pattern_space != "tone":
            levels = t["tam_levels"] * t["detail_rows"]
            need = budget.texture_bytes(shape, levels=levels) * 2  # the mip chain, and copies
            return need, f"art map {t['generator']} " + budget.describe(shape, levels=levels)
        frames = t["frames"] or None
        need = budget.texture_bytes(shape, frames=frames)
        return need, f"texture {t['generator']} " + budget.describe(shape, frames=frames)

    def look(self, **changes):
        """The :class:`tonekit.renderer.Look` (``changes`` replace fields, e.g.
        ``alpha="front"``)."""
        if not changes:
            return self.look_obj
        try:
            return self.look_obj.replace(**changes)
        except RendererError as exc:
            raise PresetError(f"{self._where()}: look: {exc}") from None

    def model_options(self) -> dict:
        """Keyword arguments of :func:`tonekit.renderer.load_model` for this preset's model."""
        return {"up_axis": self.up_axis, "crease_angle": self.crease}

    def lights(self, frame: int = 0, *, camera=None, bounds=None) -> list:
        """Renderer lights at ``frame`` (camera/bounds needed for camera/model space lights)."""
        if isinstance(frame, bool) or not isinstance(frame, int) or not 0 <= frame < self.frames:
            raise PresetError(f"frame: expected 0 <= frame < {self.frames}, got {frame!r}")
        return world_lights(
            self.light_specs,
            animation=self.animation,
            frame=frame,
            camera=camera,
            bounds=bounds,
            where=f"{self._where()}: ",
        )

    def light_angle(self, frame: int) -> float:
        """Rotation of the moving lights at ``frame``, in degrees."""
        return light_angle(self.animation, frame)

    def time(self, frame: int) -> float:
        """Tone-texture time of ``frame`` (frames of an animated texture; 0 when static)."""
        t0, t1 = self.animation["time"]
        return t0 + (t1 - t0) * frame / self.frames

    def render_settings(
        self, *, camera=None, bounds=None, shape=None, seed: int | None = None, texture=None
    ) -> RenderSettings:
        """Texture, look, per-frame lights and times, ready for ``Renderer.render``.

        CLI flags override by calling :meth:`override` first, or by passing
        ``texture`` (an array that replaces the preset's).
        """
        tex = self.make_texture(shape, seed=seed) if texture is None else texture
        frames = range(self.frames)
        return RenderSettings(
            texture=tex,
            look=self.look(),
            lights=tuple(tuple(self.lights(k, camera=camera, bounds=bounds)) for k in frames),
            times=tuple(self.time(k) for k in frames),
            fps=self.animation["fps"],
        )

    def to_dict(self) -> dict:
        """The resolved values (defaults filled in), JSON-friendly."""
        return {
            "name": self.name,
            "path": str(self.path) if self.path else None,
            "summary": self.summary,
            "figure": self.figure,
            "description": self.description,
            "model": self.model,
            "up_axis": self.up_axis,
            "crease": self.crease,
            "texture": thaw(self.texture),
            "look": thaw(self.look_spec),
            "lights": thaw(self.light_specs),
            "animation": thaw(self.animation),
        }

    def _where(self) -> str:
        return str(self.path) if self.path is not None else self.name


def _rebuild(data: dict, name: str, path: Path | None, source: str) -> Preset:
    return Preset._from_data(data, name=name, path=path, source=source)


# -------------------------------------------------------------------- checks
def _flatten(changes: Mapping, prefix: str = ""):
    """(dotted key, value) leaves of nested overrides; an empty table is a leaf (it clears)."""
    if not isinstance(changes, Mapping):
        raise PresetError(f"overrides: expected a table of key = value, got {changes!r}")
    for key, value in changes.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            yield from _flatten(value, f"{path}.")
        else:
            yield path, value


def _check_texture(t: dict, where: str, path: Path | None, *, tam: bool = False) -> dict:
    """The ``[texture]`` table checked; with ``tam`` (a look in a pattern space) the
    generator must make a tonal art map and its parameters are the TAM's."""
    if (t["generator"] is None) == (t["file"] is None):
        raise PresetError(f"{where}: texture: give exactly one of 'generator' or 'file'")
    if t["file"] is not None:
        if t["params"]:
            raise PresetError(f"{where}: texture.params: only used with a generator, not a file")
        base = path.parent if path is not None else Path.cwd()
        f = Path(t["file"])
        f = f if f.is_absolute() else (base / f)
        if not f.is_file():
            raise PresetError(f"{where}: texture.file: no such file {str(f)!r}")
        t["file"] = str(f.resolve())
        return t
    name = t["generator"]
    if name not in generators.names():
        raise PresetError(
            f"{where}: texture.generator: " + unknown("generator", name, generators.names())
        )
    gen = generators.get(name)
    if tam and gen.tam is None:
        raise PresetError(
            f"{where}: texture.generator: {name!r} makes no tonal art map, which a look with "
            f"a pattern space samples (generators with one: {', '.join(generators.tam_names())})",
            key="texture.generator",
        )
    schema = gen.tam if tam else gen
    try:
        t["params"] = schema.validate(t["params"])
    except generators.ParameterError as exc:  # names the parameter: an unknown one, or a bad value
        key = "texture.params" + (f".{exc.name}" if exc.name else "")
        raise PresetError(f"{where}: {key}: {exc.reason}", key=key, reason=exc.reason) from None
    if t["frames"] > 0 and not gen.animated:
        raise PresetError(
            f"{where}: texture.frames: generator {name!r} is not animated "
            f"(animated: {', '.join(generators.animated_names()) or 'none'})"
        )
    return t


def _make_look(data: dict, where: str):
    """The tonekit.renderer.Look of a ``[look]`` table: the Look table checks every key, once."""
    try:
        return Look.from_data(data)
    except LookError as exc:
        key = f"look.{exc.field}"
        raise PresetError(f"{where}: {key}: {exc.reason}", key=key, reason=exc.reason) from None


def _model_path(model: str, path: Path | None) -> str:
    """``builtin:NAME`` as it is; a file relative to the preset file (like texture.file)."""
    if model.startswith("builtin:") or path is None or Path(model).is_absolute():
        return model
    return str((path.parent / model).resolve())


def _check_light(spec: Mapping, where: str, i: int) -> dict:
    spec = dict(spec)
    need = "direction" if spec["kind"] == "directional" else "position"
    other = "position" if need == "direction" else "direction"
    if spec[need] is None:
        raise PresetError(f"{where}: lights[{i}].{need}: missing ({spec['kind']} light)")
    if spec[other] is not None:
        raise PresetError(f"{where}: lights[{i}].{other}: not used by a {spec['kind']} light")
    if spec["kind"] == "directional":
        if float(np.linalg.norm(spec["direction"])) < 1e-9:
            raise PresetError(f"{where}: lights[{i}].direction: must not be the zero vector")
        if spec["space"] == "model":
            spec["space"] = "world"  # a direction has no position: model space = world space
        elif spec["space"] == "view":
            spec["space"] = "camera"  # likewise, view space = camera axes
    return spec


# -------------------------------------------------------------------- lookup
def preset_names() -> list[str]:
    """Names of the presets shipped with tonekit, sorted."""
    return sorted(p.stem for p in DATA_DIR.glob("*.toml"))


def preset_path(name: str) -> Path:
    """File of a shipped preset; an unknown name suggests the closest."""
    path = DATA_DIR / f"{name}.toml"
    if not path.is_file():
        raise PresetError(unknown("preset", name, preset_names()))
    return path


def load_preset(name_or_path) -> Preset:
    """Load a preset by shipped name (``"hologram"``) or by file path.

    A string containing a path separator or ending in ``.toml`` is a file.
    """
    if isinstance(name_or_path, Preset):
        return name_or_path
    s = str(name_or_path)
    is_file = isinstance(name_or_path, Path) or s.endswith(".toml") or "/" in s or "\\" in s
    if is_file:
        path = Path(s)
        if not path.is_file():
            raise PresetError(f"preset file not found: {s!r}")
        name = path.stem
    else:
        path = preset_path(s)
        name = s
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PresetError(f"{path}: cannot read preset: {exc}") from None
    return Preset.from_text(text, name=name, path=path.resolve() if is_file else path)
