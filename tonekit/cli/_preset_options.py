"""The options that override a preset (``render``, ``shade``, ``export``), as one typed request.

:func:`preset_options` adds ``--preset``, the texture recipe (``--texture`` or
``--generator`` with ``--set``...) and the Look table's options (:mod:`._look_options`)
to a command. :meth:`PresetRequest.from_params` reads what click parsed into one frozen
:class:`PresetRequest`, and :func:`resolve_preset` turns it into the
:class:`~tonekit.presets.Preset` the command uses: the named preset (else ``default``)
with every option given applied as an override (:meth:`~tonekit.presets.Preset.override`),
validated once, an error naming the option that caused it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import click

from tonekit import budget, generators
from tonekit.presets import PresetError, load_preset

from ._common import bad_input
from ._look_options import LookOptions, look_changes, look_options, param_owners
from ._names import GENERATOR, PRESET, Choice
from ._options import SIZE, Assignment, parse_generator_sets

#: The preset a command starts from when none is named.
DEFAULT_PRESET = "default"
#: Frames of an animated generator's texture when --texture-frames is not given.
DEFAULT_TEXTURE_FRAMES = 16


def bad_value(option: str, value, why: str) -> click.BadParameter:
    """A bad option value as one line: ``Invalid value for OPTION: 'VALUE': WHY``."""
    return click.BadParameter(f"{value!r}: {why}", param_hint=option)


@dataclass(frozen=True)
class TextureOptions:
    """The texture options given: a file (``--texture``, ``--detail-at``) or a generator
    (``--generator``, ``--set``, ``--texture-size``, ``--texture-frames``, ``--seed``)."""

    file: str | None = None
    detail_at: str | None = None
    generator: str | None = None
    sets: tuple[str, ...] = ()
    size: tuple[int, int] | None = None
    frames: int | None = None
    seed: int | None = None

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> TextureOptions:
        return cls(
            file=params["texture"],
            detail_at=params["detail_at"],
            generator=params["generator"],
            sets=tuple(params["sets"]),
            size=params["texture_size"],
            frames=params["texture_frames"],
            seed=params["seed"],
        )


@dataclass(frozen=True)
class PresetRequest:
    """Everything that picks and overrides the preset of a command.

    ``lights`` are ``--light`` texts (:func:`parse_light`); ``frames``, ``fps``,
    ``up_axis`` and ``crease`` are None where not given (or where the command has no
    such option).

    Examples
    --------
    >>> req = PresetRequest(preset="hologram", look=LookOptions(fields={"alpha": "naive"}))
    >>> resolve_preset(req).look().alpha
    'naive'
    """

    preset: str | None = None
    texture: TextureOptions = field(default_factory=TextureOptions)
    look: LookOptions = field(default_factory=LookOptions)
    lights: tuple[str, ...] = ()
    frames: int | None = None
    fps: float | None = None
    up_axis: str | None = None
    crease: float | None = None

    @classmethod
    def from_params(cls, params: Mapping[str, Any], *, frames: int | None = None):
        """The preset request of a command's parsed ``params``: the options of
        :func:`preset_options`, ``--light``, and ``--fps``, ``--up-axis``, ``--crease``
        where the command has them. ``frames``: the animation's frame count, if any."""
        return cls(
            preset=params["preset"],
            texture=TextureOptions.from_params(params),
            look=LookOptions.from_params(params),
            lights=tuple(params["lights"]),
            frames=frames,
            fps=params.get("fps"),
            up_axis=params.get("up_axis"),
            crease=params.get("crease"),
        )


def parse_light(text: str) -> dict:
    """``dir:X,Y,Z[:I]`` or ``point:X,Y,Z[:I]`` (world space) -> a preset light table.

    >>> parse_light("point:0,2,3:0.5")
    {'kind': 'point', 'position': [0.0, 2.0, 3.0], 'space': 'world', 'intensity': 0.5}
    """
    parts = text.split(":")
    if len(parts) not in (2, 3) or parts[0] not in ("dir", "directional", "point"):
        raise bad_value(
            "--light", text, "expected dir:X,Y,Z[:INTENSITY] or point:X,Y,Z[:INTENSITY]"
        )
    try:
        vec = [float(v) for v in parts[1].split(",")]
        intensity = float(parts[2]) if len(parts) == 3 else 1.0
    except ValueError:
        raise bad_value("--light", text, "coordinates and intensity must be numbers") from None
    if len(vec) != 3 or not all(map(math.isfinite, [*vec, intensity])):
        raise bad_value("--light", text, "expected 3 finite comma-separated coordinates")
    point = parts[0] == "point"
    return {
        "kind": "point" if point else "directional",
        "position" if point else "direction": vec,
        "space": "world",
        "intensity": intensity,
    }


def _set_keys(ctx: click.Context) -> list[str]:
    """What ``--set`` takes, for completion: the parameters of ``--generator`` (else of the
    preset's generator), or of its tonal art map where the look samples one (as
    :func:`resolve_preset` reads them)."""
    try:
        chosen = load_preset(ctx.params.get("preset") or DEFAULT_PRESET)
    except PresetError:
        return []
    name = ctx.params.get("generator") or chosen.texture["generator"]
    if name is None:
        return []
    gen = generators.get(name)
    space = ctx.params.get("look__pattern_space") or chosen.look().pattern_space
    schema = gen.tam if space != "tone" and gen.tam is not None else gen
    return [p.name for p in schema.params]


class LightText(click.ParamType):
    """``--light``: ``dir:X,Y,Z[:I]`` or ``point:X,Y,Z[:I]``, checked while click parses
    (:func:`parse_light`) and kept as typed."""

    name = "dir:X,Y,Z[:I]|point:X,Y,Z[:I]"

    def convert(self, value, param, ctx):
        parse_light(str(value))
        return value


def texture_changes(texture: TextureOptions, preset, *, tam: bool = False) -> tuple[dict, dict]:
    """(preset overrides, {preset key: option}) for the texture options that were given.

    With ``tam`` (the look samples a tonal art map) ``--set`` names the TAM's parameters."""
    t = texture
    changes: dict = {}
    origin = {
        "texture.file": "--texture",
        "texture.generator": "--generator",
        "texture.shape": "--texture-size",
        "texture.frames": "--texture-frames",
        "texture.seed": "--seed",
        "texture.detail_at": "--detail-at",
    }
    if t.file is not None:
        if t.generator is not None or t.sets:
            raise click.UsageError("give --texture FILE or --generator NAME [--set ...], not both")
        if t.frames is not None:
            raise bad_value("--texture-frames", t.frames, "applies to --generator, not --texture")
        path = Path(t.file)
        if not path.is_file():
            raise bad_input("--texture", t.file, "no such file")
        # The preset's generator, its parameters and frame count belong to its own texture.
        changes.update({"texture.generator": {}, "texture.params": {}, "texture.frames": {}})
        changes["texture.file"] = str(path.resolve())
    if t.generator is not None:  # a known name: --generator's type checked it
        changes.update({"texture.file": {}, "texture.params": {}, "texture.frames": {}})
        changes["texture.generator"] = t.generator
    name = t.generator or (None if t.file else preset.texture["generator"])
    if t.sets:
        if name is None:
            raise click.UsageError("--set: this preset's texture is a file, not a generator")
        gen = generators.get(name)
        if tam and gen.tam is None:
            raise bad_value(
                "--generator",
                name,
                "makes no tonal art map for a pattern space "
                f"(generators with one: {', '.join(generators.tam_names())})",
            )
        params = parse_generator_sets(gen.tam if tam else gen, t.sets)
        for key, value in params.items():
            changes[f"texture.params.{key}"] = value
            origin[f"texture.params.{key}"] = "--set"
    gen = generators.get(name) if name is not None else None
    if t.frames is not None:
        if gen is None or not gen.animated:
            raise bad_value("--texture-frames", t.frames, f"generator {name!r} is not animated")
        changes["texture.frames"] = t.frames
    elif t.generator is not None and gen.animated:
        changes["texture.frames"] = DEFAULT_TEXTURE_FRAMES  # an animation loops it once
    if t.size is not None:
        changes["texture.shape"] = [t.size[1], t.size[0]]
    if t.seed is not None:
        changes["texture.seed"] = t.seed
    if t.detail_at is not None:
        changes["texture.detail_at"] = t.detail_at
    return changes, origin


def _option_error(exc, origin: dict):
    """A preset error caused by an option, re-worded to name the option."""
    key = getattr(exc, "key", None)
    option = origin.get(key) if key else None
    if option is None and key:  # look.params.r -> --param, look.outline.width -> ...
        option = next((o for k, o in origin.items() if key.startswith(k + ".")), None)
    if option is None:
        return exc
    reason = exc.reason
    name = key.removeprefix("look.params.")
    if key.startswith("look.params.") and "unknown" in reason and (owners := param_owners(name)):
        reason += f"; {name!r} belongs to {' or '.join(owners)}"
    return click.BadParameter(reason, param_hint=option)


def resolve_preset(req: PresetRequest):
    """The :class:`~tonekit.presets.Preset` of ``req``: its preset (default
    :data:`DEFAULT_PRESET`) with every option given applied as an override. An error
    caused by an option names that option."""
    chosen = load_preset(req.preset or DEFAULT_PRESET)
    space = req.look.fields.get("pattern_space") or chosen.look().pattern_space
    changes, origin = texture_changes(req.texture, chosen, tam=space != "tone")
    more, more_origin = look_changes(
        req.look, preset_outline=chosen.look_spec.get("outline"), preset_look=chosen.look_spec
    )
    changes.update(more)
    origin.update(more_origin)
    lights = [parse_light(t) for t in req.lights]
    if lights:
        changes["lights"] = lights
    for option, key, value in (
        ("--frames", "animation.frames", req.frames),
        ("--fps", "animation.fps", req.fps),
        ("--up-axis", "preset.up_axis", req.up_axis),
        ("--crease", "preset.crease", req.crease),
    ):
        origin[key] = option
        if value is not None:
            changes[key] = value
    try:
        return chosen.override(changes)
    except PresetError as exc:
        raise _option_error(exc, origin) from None


def preset_options(func):
    """The options that pick and override a preset (``render``, ``shade``, ``export``):
    ``--preset``, the texture recipe (--texture / --generator / --set ...) and the Look
    table's options."""
    options = [
        click.option(
            "--preset",
            type=PRESET,
            default=None,
            help=f"Start from an effect preset (tonekit presets list; default "
            f"{DEFAULT_PRESET!r}); every option given here overrides it.",
        ),
        click.option(
            "--texture",
            type=click.Path(dir_okay=False),
            default=None,
            help="Tone texture file (multi-frame GIF/TIFF/EXR = animated); replaces the preset's.",
        ),
        click.option(
            "--detail-at",
            type=Choice(["top", "bottom"]),
            default=None,
            help="Where the --texture file keeps full detail (default top).",
        ),
        click.option(
            "--generator",
            type=GENERATOR,
            default=None,
            help="Tone texture generator (tonekit texture list).",
        ),
        click.option(
            "--set",
            "sets",
            multiple=True,
            type=Assignment(complete=_set_keys),
            help="Generator parameter; repeatable.",
        ),
        click.option("--texture-size", type=SIZE, default=None, help="Generated texture size WxH."),
        click.option(
            "--texture-frames",
            type=click.IntRange(min=1, max=1024),
            default=None,
            help=f"Frames of an animated generator's texture (default {DEFAULT_TEXTURE_FRAMES}).",
        ),
        click.option("--seed", type=click.IntRange(min=0), default=None, help="Generator seed."),
    ]
    for option in reversed(options):
        func = option(func)
    return look_options(func)


def check_texture_budget(preset, limit) -> None:
    """Refuse (:class:`tonekit.budget.BudgetError`) a preset whose generated texture or
    art map would not fit ``limit``, before a command loads a model or reads passes
    (:meth:`tonekit.presets.Preset.texture_need`, which making the texture checks again)."""
    need, words = preset.texture_need()
    if need:
        budget.check_memory(need, limit=limit, what=words)
