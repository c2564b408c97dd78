"""``tonekit export SCENE.toml``: a scene's export, with the rules of ``tonekit render
SCENE.toml``: its objects keep their own looks (``--preset`` and the options that set one
look or texture are refused), and what a scene has once (``--size``, the camera options,
``--light``, ``--background``, ``--samples``, the outline options, ``--time``) overrides
it. Imported only for a scene file, as ``render`` imports its scene module.
"""

from __future__ import annotations

import click

from tonekit import budget
from tonekit.export import ExportError, check_export_dest, export_scene_file
from tonekit.scenes import SceneError, load_scene_file

from ._export_errors import option_for
from .render_scene import _frame_changes, _refuse_look_options


def export_scene_file_cli(req) -> None:
    """Write the export of the scene file ``req`` names (a
    :class:`~tonekit.cli.export.ExportRequest` whose model is the scene file)."""
    if req.preset.preset is not None:
        raise click.UsageError(
            "--preset: a scene's objects name their presets ([[objects]] preset in the file)"
        )
    _refuse_look_options(req)
    path = req.scene.model
    limit = budget.max_memory(req.max_memory)
    check_export_dest(req.output, inputs={"SCENE": path})
    ctx = click.get_current_context()
    size_given = ctx.get_parameter_source("size") is not click.core.ParameterSource.DEFAULT
    scene = load_scene_file(path)
    changes = _frame_changes(req, size_given)
    if changes:
        try:
            scene = scene.override(changes)
        except SceneError as exc:
            raise click.BadParameter(getattr(exc, "reason", str(exc))) from None
    try:
        dest = export_scene_file(
            scene,
            req.output,
            target=req.target,
            three_url=req.three_url,
            bundle_three=req.bundle_three,
            max_memory=limit,
            time=req.scene.time or 0.0,
            camera=dict(req.scene.camera),
        )
    except ExportError as exc:
        raise click.ClickException(f"{option_for(exc.key)}: {exc.reason}") from None
    if not req.quiet:
        w, h = scene.render.size
        n = len(scene.objects)
        click.echo(f"wrote {dest}/ ({req.target}, {w}x{h}, scene of {n} object(s))")
