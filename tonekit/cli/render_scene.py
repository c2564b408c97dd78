"""``tonekit render SCENE.toml``: a scene's frame, or its shot on Dask workers.

A positional ``.toml`` is a scene file (:mod:`tonekit.scenes`); ``--preset`` keeps its
meaning for a model, and a scene's objects name their own presets, so it and the options
that change one look or texture (``--detail``, ``--generator``...) are refused with a
scene. What a scene has once can be set from the command line: ``--size``, the camera
options, ``--light`` (replaces the scene's lights), ``--background``, ``--samples``, the
outline options, ``--frames`` and ``--fps`` (its ``[animation]``), ``--time``. The frames
of a shot run as tasks (:func:`tonekit.scenes.shot.render_shot`): here, in ``--workers``
local processes or on the ``--scheduler`` cluster, with the same bytes.
"""

from __future__ import annotations

import click

from tonekit.renderer.look import FIELD, OUTLINE_FIELDS

#: Frame outputs that hold several frames.
_ANIMATION_EXTS = (".gif", ".mp4", ".tif", ".tiff", ".exr")
#: Look fields a scene has once, in its [render] table.
_FRAME_FIELDS = ("background", "samples")
#: Options of ``render`` that name one texture (a scene's objects have their own).
_TEXTURE_OPTIONS = {
    "texture": "--texture",
    "detail_at": "--detail-at",
    "generator": "--generator",
    "sets": "--set",
    "texture_size": "--texture-size",
    "texture_frames": "--texture-frames",
    "seed": "--seed",
    "up_axis": "--up-axis",
    "crease": "--crease",
}


def _refuse_look_options(opts: dict) -> None:
    """A scene's objects have their own looks: an option that sets one look is refused."""
    bad = [flag for key, flag in _TEXTURE_OPTIONS.items() if opts.get(key) not in (None, ())]
    for f in FIELD.values():
        if f.name in _FRAME_FIELDS or f.kind == "table":
            continue
        if opts.get(f"look__{f.name}") not in (None, ()):
            bad.append(f.option)
    if bad:
        raise click.UsageError(
            f"{', '.join(bad)}: sets one look or texture; a scene's objects have their own "
            "(their preset and [objects.look] in the scene file)"
        )


def _frame_changes(opts: dict, size_given: bool) -> dict:
    """Scene overrides from the options a scene has once ([render], [lights])."""
    from ._look_options import _value
    from .render import parse_light

    changes: dict = {}
    if size_given:
        changes["render.size"] = list(opts["size"])
    for name in _FRAME_FIELDS:
        raw = opts.get(f"look__{name}")
        if raw is not None:
            changes[f"render.{name}"] = _value(FIELD[name], raw)
    outline_flag = opts.get("look__outline")
    sub = {
        f.name: _value(f, opts[f"outline__{f.name}"])
        for f in OUTLINE_FIELDS
        if opts.get(f"outline__{f.name}") is not None
    }
    if outline_flag is False:
        if sub:
            raise click.UsageError("--outline-*: cannot be combined with --no-outline")
        changes["render.outline"] = None
    elif outline_flag or sub:
        changes["render.outline"] = sub
    lights = [parse_light(t) for t in opts.get("lights", ())]
    if lights:
        changes["lights"] = lights
    return changes


def render_scene_file(scene_path: str, *, preset, output: str, opts: dict) -> None:
    """Run ``tonekit render SCENE.toml`` with the command's options ``opts``."""
    from pathlib import Path

    from tonekit import budget
    from tonekit.outputs import Outputs
    from tonekit.scenes import SceneError, load_scene_file
    from tonekit.scenes.shot import is_frame_pattern, render_shot

    if preset is not None:
        raise click.UsageError(
            "--preset: a scene's objects name their presets ([[objects]] preset in the file)"
        )
    _refuse_look_options(opts)
    ctx = click.get_current_context()
    size_given = ctx.get_parameter_source("size") is not click.core.ParameterSource.DEFAULT
    workers, scheduler = opts.get("workers") or 1, opts.get("scheduler")
    frames, fps = opts.get("frames"), opts.get("fps")
    aov, quiet = opts.get("aov"), opts.get("quiet", False)
    limit = budget.max_memory(opts.get("max_memory"))
    scene = load_scene_file(scene_path)
    changes = _frame_changes(opts, size_given)
    if frames is not None:
        changes["animation.frames"] = frames
    if fps is not None:
        changes["animation.fps"] = fps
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
    checks = Outputs(inputs={"SCENE": scene_path})
    checks.add(first, option="-o/--output")  # the folder and the format, before any work
    if aov is not None:
        checks.add(aov, option="--aov", formats=(".exr",))
    camera = {k: opts.get(k) for k in ("eye", "target", "up", "fov", "near", "far", "view")}
    options = {"time": opts.get("time_", 0.0), "max_memory": limit, **camera}
    n = render_shot(
        scene,
        output=output,
        aov=aov,
        workers=workers,
        scheduler=scheduler,
        quiet=quiet,
        options=options,
    )
    what = f"{n} frames, " if n > 1 else ""
    click.echo(f"wrote {output} ({what}{w}x{h})" + (f" and {aov}" if aov else ""))
