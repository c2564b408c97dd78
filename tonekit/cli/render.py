"""``tonekit render``: X-Toon render of a model with a tone texture (PNG, GIF/MP4, EXR AOVs).

There is one path from options to pixels: a preset (``--preset``, else ``default``)
with the options given on the command line applied as overrides
(:meth:`tonekit.presets.Preset.override`), validated once. The command reads its options
once into a frozen :class:`RenderRequest` (the preset's overrides, the scene, the outputs)
and every step after reads the request. The look options are generated from the Look
table (:mod:`tonekit.cli._look_options`), the camera options from the camera table
(:mod:`tonekit.camera_options`). Every bad value is one line naming the option; the
outputs are checked before any work and written together at the end, or not at all
(:class:`tonekit.outputs.Outputs`).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import click
import numpy as np

from tonekit import budget, io, renderer
from tonekit.outputs import Outputs
from tonekit.passes import camera_to_attributes
from tonekit.presets import PRESET_SCHEMA
from tonekit.progress import track

from ._common import OneLineCommand
from ._names import MODEL
from ._options import TIME_OPTION, DescriptorType, Params, max_memory_option, quiet_option
from ._preset_options import (
    PresetRequest,
    bad_value,
    check_texture_budget,
    preset_options,
    resolve_preset,
)
from ._scene_options import SceneRequest, load_cli_scene, scene_options

#: The module that renders a scene file (SCENE.toml: tonekit.scenes, shots on Dask),
#: imported only for one: a model's render does not pay for it.
_SCENE_FILE = "tonekit.cli.render_scene"
#: Outputs that hold several frames.
_ANIMATION_EXTS = (".gif", ".mp4", ".tif", ".tiff", ".exr")


@dataclass(frozen=True)
class RenderRequest:
    """One ``tonekit render``: the preset and its overrides, the scene, the outputs."""

    preset: PresetRequest
    scene: SceneRequest
    output: str
    aov: str | None = None
    frames: int | None = None  # --frames: an animation of that many frames
    fps: float | None = None
    quiet: bool = False
    max_memory: str | None = None
    workers: int | None = None  # a scene's shot: local worker processes
    scheduler: str | None = None  # a scene's shot: a dask.distributed scheduler

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> RenderRequest:
        return cls(
            preset=PresetRequest.from_params(params, frames=params["frames"]),
            scene=SceneRequest.from_params(params),
            output=params["output"],
            aov=params["aov"],
            frames=params["frames"],
            fps=params["fps"],
            quiet=params["quiet"],
            max_memory=params["max_memory"],
            workers=params["workers"],
            scheduler=params["scheduler"],
        )

    @property
    def is_scene_file(self) -> bool:
        """MODEL is a scene file (``SCENE.toml``): several objects, each with its own look."""
        return self.scene.model is not None and self.scene.model.lower().endswith(".toml")


#: --frames and --fps take what a preset's [animation] takes (its schema keys: one limit).
ANIMATION_KEYS = PRESET_SCHEMA["animation"].keys


@click.command(cls=OneLineCommand)
@click.argument("model", metavar="[MODEL|builtin:NAME]", type=MODEL, required=False)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output image (.png .jpg .tif .exr .webp); .gif/.mp4 (or .tif/.exr) for an animation.",
)
@preset_options
@scene_options
@click.option(
    "--frames",
    type=DescriptorType(ANIMATION_KEYS["frames"]),
    default=None,
    help="Render an animation of F frames (GIF, MP4, multi-frame TIFF/EXR).",
)
@click.option(
    "--fps",
    type=DescriptorType(ANIMATION_KEYS["fps"]),
    default=None,
    help="Frames per second of an animation (default: the preset's, 12).",
)
@TIME_OPTION
@click.option(
    "--aov",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also write the AOVs (first frame) as a multi-channel .exr.",
)
@max_memory_option
@quiet_option
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="A scene's shot: render its frames in N local worker processes (tonekit[cluster]).",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="A scene's shot: render its frames on this dask.distributed scheduler.",
)
def render(**params):
    """Render MODEL (a file or builtin:NAME) with a tone texture, or a scene (SCENE.toml).

    The options override a preset: --preset NAME, else 'default' (a cel ramp, x = N.L,
    full detail). Options not given keep the preset's values. A SCENE.toml file draws its
    objects, each with its own preset and look (see tonekit.scenes); --frames N renders its
    shot, here or on Dask workers (--workers, --scheduler).

    \b
    Examples:
      tonekit render builtin:spot -o spot.png --generator xtoon_lod --detail depth
      tonekit render builtin:bunny -o bunny.png --preset hatching --no-blend
      tonekit render builtin:sphere -o holo.gif --generator hologram --frames 24
      tonekit render --preset hologram -o holo.png --alpha naive
      tonekit render scene.toml -o 'shot/f.####.png' --frames 240 --workers 4
    """
    p = Params(params)
    req = RenderRequest.from_params(p)
    p.check_all_read()
    if req.is_scene_file:
        importlib.import_module(_SCENE_FILE).render_scene_file(req)
        return
    for option, value in (("--workers", req.workers), ("--scheduler", req.scheduler)):
        if value is not None:
            raise click.UsageError(f"{option}: renders a scene's shot (SCENE.toml)")
    run_render(req)


def run_render(req: RenderRequest) -> None:
    """Render what ``req`` asks and write its outputs (all of them, or none)."""
    output, aov, frames, size = req.output, req.aov, req.frames, req.scene.size
    limit = budget.max_memory(req.max_memory)
    out_ext = Path(output).suffix.lower()
    if frames is not None and out_ext not in _ANIMATION_EXTS:
        raise bad_value(
            "-o/--output", output, "an animation (--frames) needs .gif, .mp4, .tif or .exr"
        )

    chosen = resolve_preset(req.preset)
    outputs = Outputs(
        inputs={
            "MODEL": req.scene.model or chosen.model,
            "--texture": chosen.texture["file"],
            "--preset": chosen.path,
        }
    )
    outputs.add(output, option="-o/--output")
    if aov is not None:
        outputs.add(aov, option="--aov", formats=(".exr",))

    animated_out = out_ext in (".gif", ".mp4") or frames is not None
    count = chosen.frames if animated_out else 1
    check_texture_budget(chosen, limit)
    samples = chosen.look().samples
    budget.check_memory(
        budget.render_bytes(size, samples=samples, frames=count),
        limit=limit,
        what=f"render of {count} frame(s) at {size[0]}x{size[1]} with {samples} samples",
    )

    texture_given = req.preset.texture.file is not None
    scene = load_cli_scene(chosen, req.scene, texture_given=texture_given, max_memory=limit)
    meshes, camera, settings, bounds = scene.meshes, scene.camera, scene.settings, scene.bounds
    if count > 1 and settings.texture.ndim == 3 and chosen.animation["lights"] is None:
        raise bad_value(
            "--frames",
            count,
            "needs an animated texture (an animated --generator, or a multi-frame --texture) "
            "or a preset with moving lights; with a static one every frame is the same",
        )
    if out_ext == ".mp4" and count == 1:
        raise bad_value("-o/--output", output, ".mp4 needs an animation (--frames F with F > 1)")
    images, first = [], None
    with renderer.Renderer(size=size) as r:
        for k in track(range(count), desc="render", quiet=req.quiet or count == 1):
            f = r.render(
                meshes,
                settings.texture,
                camera=camera,
                lights=list(settings.lights[k]),
                look=settings.look,
                time=settings.times[k] + req.scene.time,
                aovs=aov is not None and k == 0,
            )
            if first is None:
                first = f
            images.append(f.color)
    with outputs.commit():
        if animated_out:
            io.write_frames(outputs.stage(output), np.stack(images), fps=settings.fps)
        else:
            io.write_image(outputs.stage(output), first.color)
        if aov is not None:
            # The camera goes along (OpenEXR's worldToCamera/worldToNDC): shade needs no flags.
            io.write_channels(
                outputs.stage(aov),
                first.aov_channels(),
                attributes=camera_to_attributes(camera, size, bounds),
            )
    what = f"{len(images)} frames, " if animated_out else ""
    click.echo(f"wrote {output} ({what}{size[0]}x{size[1]})" + (f" and {aov}" if aov else ""))
