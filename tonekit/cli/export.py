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

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import click

from tonekit import budget
from tonekit.export import TARGET_NAMES, ExportError, check_export_dest, export_scene

from ._common import OneLineCommand
from ._export_errors import option_for
from ._names import MODEL, Choice
from ._options import TIME_OPTION, Params, max_memory_option, quiet_option
from ._preset_options import PresetRequest, check_texture_budget, preset_options, resolve_preset
from ._scene_options import SceneRequest, load_cli_scene, scene_options

#: The module that exports a scene file (SCENE.toml; it reads render's scene rules,
#: tonekit.cli.render_scene), imported only for one, as ``render`` does.
_SCENE_FILE = "tonekit.cli.export_scene"


@dataclass(frozen=True)
class ExportRequest:
    """One ``tonekit export``: the target and folder, the preset and its overrides, the
    scene the look is seen in, and the three.js page's options."""

    target: str
    output: str
    preset: PresetRequest
    scene: SceneRequest
    three_url: str | None = None
    bundle_three: bool = False
    quiet: bool = False
    max_memory: str | None = None

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> ExportRequest:
        return cls(
            target=params["export_target"],
            output=params["output"],
            preset=PresetRequest.from_params(params),
            scene=SceneRequest.from_params(params),
            three_url=params["three_url"],
            bundle_three=params["bundle_three"],
            quiet=params["quiet"],
            max_memory=params["max_memory"],
        )

    @property
    def is_scene_file(self) -> bool:
        """MODEL is a scene file (``SCENE.toml``): several objects, each with its own look."""
        return self.scene.model is not None and self.scene.model.lower().endswith(".toml")


@click.command(cls=OneLineCommand)
@click.argument("model", metavar="[MODEL|builtin:NAME]", type=MODEL, required=False)
@click.option(
    "--target",
    "export_target",
    type=Choice(TARGET_NAMES),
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
@max_memory_option
@quiet_option
def export(**params):
    """Export a look, its tone texture and MODEL for three.js, GLSL or Blender.

    MODEL may be a scene file, SCENE.toml: every object with its own look, and its shadows.

    Prints what it wrote unless -q.

    \b
    Examples:
      tonekit export builtin:spot --preset classic_toon --target threejs -o toon-web
      tonekit export --preset xtoon_lod --target glsl -o lod-glsl
      tonekit export --preset hologram --target threejs --bundle-three -o holo
      tonekit export scene.toml --target threejs -o scene-web
    """
    p = Params(params)
    req = ExportRequest.from_params(p)
    p.check_all_read()
    if req.is_scene_file:
        importlib.import_module(_SCENE_FILE).export_scene_file_cli(req)
        return
    run_export(req)


def run_export(req: ExportRequest) -> None:
    """Write the export ``req`` asks for."""
    check_export_dest(
        req.output,
        inputs={
            "MODEL": req.scene.model,
            "--preset": req.preset.preset,
            "--texture": req.preset.texture.file,
        },
    )
    limit = budget.max_memory(req.max_memory)
    chosen = resolve_preset(req.preset)
    check_texture_budget(chosen, limit)
    scene = load_cli_scene(
        chosen, req.scene, texture_given=req.preset.texture.file is not None, max_memory=limit
    )
    try:
        dest = export_scene(
            scene,
            req.output,
            target=req.target,
            three_url=req.three_url,
            bundle_three=req.bundle_three,
        )
    except ExportError as exc:
        raise click.ClickException(f"{option_for(exc.key)}: {exc.reason}") from None
    if not req.quiet:
        w, h = scene.size
        click.echo(f"wrote {dest}/ ({req.target}, {w}x{h}, preset {chosen.name})")
