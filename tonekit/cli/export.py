"""``tonekit export``: a look out of tonekit, for three.js, plain GLSL or Blender.

The look comes from a preset overridden by the same options as ``tonekit render``, seen
in the same scene (model, size, camera, lights, the same default framing), so the export
draws the frame ``tonekit render`` draws with the same options. See
:mod:`tonekit.export` for what the folder holds.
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
@click.argument("model", metavar="[MODEL|builtin:NAME]", required=False)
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
    """Export a look, its tone texture and MODEL for three.js, GLSL or Blender.

    \b
    Examples:
      tonekit export builtin:spot --preset classic_toon --target threejs -o toon-web
      tonekit export --preset xtoon_lod --target glsl -o lod-glsl
      tonekit export --preset hologram --target threejs --bundle-three -o holo
    """
    from tonekit.export import ExportError, check_export_dest, export_scene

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
