"""``tonekit export``: a look, or a scene, out of tonekit, for three.js, plain GLSL or Blender.

The look comes from a preset overridden by the same options as ``tonekit render``, seen
in the same scene (model, size, camera, lights, the same default framing), so the export
draws the frame ``tonekit render`` draws with the same options. A positional ``.toml`` is
a scene file, with the rules of ``tonekit render SCENE.toml``: its objects keep their own
looks (``--preset`` and the options that set one look or texture are refused), and what a
scene has once (``--size``, the camera options, ``--light``, ``--background``,
``--samples``, the outline options, ``--time``) overrides it. See :mod:`tonekit.export`
for what the folder holds.
"""

from __future__ import annotations

import click

from tonekit.export import TARGET_NAMES

from ._common import OneLineCommand
from ._options import TIME_OPTION
from .render import cli_scene, preset_options, render_preset, scene_options


def _option_for(key: str) -> str:
    """The option that sets an export error's key (``look.alpha`` -> ``--alpha``)."""
    from tonekit.renderer.look import FIELD

    name = key.removeprefix("look.")
    if key.startswith("look.") and name in FIELD and FIELD[name].option:
        return FIELD[name].option
    return key


@click.command(cls=OneLineCommand)
@click.argument("model", metavar="[MODEL|builtin:NAME|SCENE.toml]", required=False)
@click.option(
    "--target",
    "export_target",
    type=click.Choice(TARGET_NAMES),
    required=True,
    help="What to export for: a three.js page and module, plain GLSL 330 + ES 3.00 "
    "shaders, or a Blender script that builds the node group.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(file_okay=False),
    required=True,
    help="Folder to write (a previous export there is replaced; any other non-empty "
    "folder is refused).",
)
@click.option(
    "--preset",
    default=None,
    metavar="NAME|FILE",
    help="Start from an effect preset (default 'default'); every option given overrides it.",
)
@preset_options
@scene_options(target_flags=("--camera-target",))
@click.option(
    "--three-url",
    default=None,
    metavar="URL",
    help="threejs: where the page's import map finds three.js (default: the pinned npm "
    "package on the jsDelivr CDN).",
)
@click.option(
    "--bundle-three",
    is_flag=True,
    help="threejs: copy three.js (installed from npm into the cache on first use) beside "
    "the page, so the folder works offline.",
)
@TIME_OPTION
@click.option("-q", "--quiet", is_flag=True, help="Print nothing on success.")
def export(model, export_target, output, preset, **opts):
    """Export a look, its tone texture and MODEL (or a scene, SCENE.toml: every object
    with its own look, and its shadows) for three.js, GLSL or Blender.

    \b
    Examples:
      tonekit export builtin:spot --preset classic_toon --target threejs -o toon-web
      tonekit export --preset xtoon_lod --target glsl -o lod-glsl
      tonekit export --preset hologram --target threejs --bundle-three -o holo
      tonekit export scene.toml --target threejs -o scene-web
    """
    from tonekit.export import ExportError, check_export_dest, export_scene

    if model is not None and model.lower().endswith(".toml"):
        return _export_scene_file(model, export_target, output, preset, opts)

    check_export_dest(
        output, inputs={"MODEL": model, "--preset": preset, "--texture": opts["texture"]}
    )
    three_url, bundle, quiet = opts.pop("three_url"), opts.pop("bundle_three"), opts.pop("quiet")
    texture_given = opts["texture"] is not None
    chosen = render_preset(preset, opts)
    scene = cli_scene(
        chosen, model, opts.pop("size"), opts, texture_given=texture_given, time=opts.pop("time_")
    )
    try:
        dest = export_scene(
            scene, output, target=export_target, three_url=three_url, bundle_three=bundle
        )
    except ExportError as exc:
        raise click.ClickException(f"{_option_for(exc.key)}: {exc.reason}") from None
    if not quiet:
        w, h = scene.size
        click.echo(f"wrote {dest}/ ({export_target}, {w}x{h}, preset {chosen.name})")


def _export_scene_file(path: str, target: str, output: str, preset, opts: dict) -> None:
    """``tonekit export SCENE.toml``: the scene's export, its options as ``render``'s."""
    from tonekit.export import ExportError, check_export_dest, export_scene_file
    from tonekit.scenes import SceneError, load_scene_file

    from .render_scene import _frame_changes, _refuse_look_options

    if preset is not None:
        raise click.UsageError(
            "--preset: a scene's objects name their presets ([[objects]] preset in the file)"
        )
    _refuse_look_options(opts)
    check_export_dest(output, inputs={"SCENE": path})
    ctx = click.get_current_context()
    size_given = ctx.get_parameter_source("size") is not click.core.ParameterSource.DEFAULT
    scene = load_scene_file(path)
    changes = _frame_changes(opts, size_given)
    if changes:
        try:
            scene = scene.override(changes)
        except SceneError as exc:
            raise click.BadParameter(getattr(exc, "reason", str(exc))) from None
    view = {k: opts.get(k) for k in ("eye", "target", "up", "fov", "near", "far", "view")}
    try:
        dest = export_scene_file(
            scene,
            output,
            target=target,
            three_url=opts.get("three_url"),
            bundle_three=opts.get("bundle_three", False),
            max_memory=opts.get("max_memory"),
            time=opts.get("time_") or 0.0,
            camera=view,
        )
    except ExportError as exc:
        raise click.ClickException(f"{_option_for(exc.key)}: {exc.reason}") from None
    if not opts.get("quiet"):
        w, h = scene.render.size
        n = len(scene.objects)
        click.echo(f"wrote {dest}/ ({target}, {w}x{h}, scene of {n} object(s))")
