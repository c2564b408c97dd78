"""``tonekit render SCENE.toml``: a scene's frame, or its shot on Dask workers.

A positional ``.toml`` is a scene file (:mod:`tonekit.scenes`); ``--preset`` keeps its
meaning for a model, and a scene's objects name their own presets, so it and the options
that change one look or texture (``--detail``, ``--generator``...) are refused with a
scene. What a scene has once can be set from the command line: ``--size``, the camera
options, ``--light`` (replaces the scene's lights), ``--background``, ``--samples``, the
outline options, ``--frames`` and ``--fps`` (its ``[animation]``), ``--time``. The frames
of a shot run as tasks (:func:`tonekit.scenes.shot.render_shot`): here, in ``--workers``
local processes or on the ``--scheduler`` cluster, with the same bytes.

It reads the same typed request as a model's render (:class:`tonekit.cli.render.RenderRequest`).
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import click

from tonekit import budget
from tonekit.outputs import Outputs
from tonekit.renderer.look import FIELD, OUTLINE_FIELD
from tonekit.scenes import SceneError, load_scene_file
from tonekit.scenes.shot import is_frame_pattern, render_shot

from ._look_options import _value
from ._preset_options import TextureOptions, parse_light

#: Frame outputs that hold several frames.
_ANIMATION_EXTS = (".gif", ".mp4", ".tif", ".tiff", ".exr")
#: Look fields a scene has once, in its [render] table.
_FRAME_FIELDS = ("background", "samples")
#: The option of each texture field (a scene's objects have their own textures).
_TEXTURE_OPTIONS = {
    "file": "--texture",
    "detail_at": "--detail-at",
    "generator": "--generator",
    "sets": "--set",
    "size": "--texture-size",
    "frames": "--texture-frames",
    "seed": "--seed",
}


def _refuse_look_options(req) -> None:
    """A scene's objects have their own looks: an option that sets one look is refused."""
    texture: TextureOptions = req.preset.texture
    bad = [
        _TEXTURE_OPTIONS[f.name]
        for f in fields(texture)
        if getattr(texture, f.name) not in (None, ())
    ]
    bad += [
        flag
        for flag, v in (("--up-axis", req.preset.up_axis), ("--crease", req.preset.crease))
        if v is not None
    ]
    bad += [FIELD[name].option for name in req.preset.look.fields if name not in _FRAME_FIELDS]
    if req.preset.look.params:
        bad.append(next(f.option for f in FIELD.values() if f.kind == "free"))
    if bad:
        raise click.UsageError(
            f"{', '.join(bad)}: sets one look or texture; a scene's objects have their own "
            "(their preset and [objects.look] in the scene file)"
        )


def _frame_changes(req, size_given: bool) -> dict:
    """Scene overrides from the options a scene has once ([render], [lights])."""
    look = req.preset.look
    changes: dict = {}
    if size_given:
        changes["render.size"] = list(req.scene.size)
    for name in _FRAME_FIELDS:
        if name in look.fields:
            changes[f"render.{name}"] = _value(FIELD[name], look.fields[name])
    sub = {name: _value(OUTLINE_FIELD[name], raw) for name, raw in look.outline_fields.items()}
    if look.outline is False:
        if sub:
            raise click.UsageError("--outline-*: cannot be combined with --no-outline")
        changes["render.outline"] = None
    elif look.outline or sub:
        changes["render.outline"] = sub
    lights = [parse_light(t) for t in req.preset.lights]
    if lights:
        changes["lights"] = lights
    return changes


def render_scene_file(req) -> None:
    """Run ``tonekit render SCENE.toml`` for ``req`` (a
    :class:`~tonekit.cli.render.RenderRequest` whose model is the scene file)."""
    if req.preset.preset is not None:
        raise click.UsageError(
            "--preset: a scene's objects name their presets ([[objects]] preset in the file)"
        )
    _refuse_look_options(req)
    ctx = click.get_current_context()
    size_given = ctx.get_parameter_source("size") is not click.core.ParameterSource.DEFAULT
    output, aov = req.output, req.aov
    limit = budget.max_memory(req.max_memory)
    scene = load_scene_file(req.scene.model)
    changes = _frame_changes(req, size_given)
    if req.frames is not None:
        changes["animation.frames"] = req.frames
    if req.fps is not None:
        changes["animation.fps"] = req.fps
    if changes:
        try:
            scene = scene.override(changes)
        except SceneError as exc:
            raise click.BadParameter(getattr(exc, "reason", str(exc))) from None
    count = scene.frames
    ext = Path(output).suffix.lower()
    pattern = is_frame_pattern(output)
    if count > 1 and not pattern and ext not in _ANIMATION_EXTS:
        raise click.BadParameter(
            f"{output!r}: a shot of {count} frames needs a frame pattern (shot.####.png) or "
            ".gif, .mp4, .tif or .exr",
            param_hint="-o/--output",
        )
    if ext == ".mp4" and count == 1:
        raise click.BadParameter(
            f"{output!r}: .mp4 needs an animation (--frames F with F > 1)", param_hint="-o/--output"
        )
    w, h = scene.render.size
    kept = 1 if pattern else count  # a pattern's frames are written as they come
    budget.check_memory(
        budget.render_bytes((w, h), samples=scene.render.samples, frames=kept),
        limit=limit,
        what=f"render of {count} frame(s) at {w}x{h} with {scene.render.samples} samples",
    )
    first = output.replace("#", "0") if pattern else output
    checks = Outputs(inputs={"SCENE": req.scene.model})
    checks.add(first, option="-o/--output")  # the folder and the format, before any work
    if aov is not None:
        checks.add(aov, option="--aov", formats=(".exr",))
    options = {"time": req.scene.time, "max_memory": limit, **req.scene.camera}
    n = render_shot(
        scene,
        output=output,
        aov=aov,
        workers=req.workers or 1,
        scheduler=req.scheduler,
        quiet=req.quiet,
        options=options,
    )
    what = f"{n} frames, " if n > 1 else ""
    click.echo(f"wrote {output} ({what}{w}x{h})" + (f" and {aov}" if aov else ""))
