"""``tonekit shade``: X-Toon as a compositing step on another renderer's passes.

PASSES is one EXR of render passes (tonekit's ``render --aov``, Blender's view-layer EXR,
or anything a channel map describes) or a frame pattern (``shot/passes.####.exr``,
Blender's ``#``, or ``%04d``) with ``--frames``. The look comes from a preset overridden
by the same options as ``tonekit render``; the shading is :meth:`tonekit.renderer.Renderer.shade`,
the same GLSL functions as the mesh renderer. Frames are independent: they run in this
process, in ``--workers N`` local processes, or on a ``dask.distributed`` cluster
(``--scheduler``), with the same bytes.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import click

from tonekit import budget
from tonekit.camera_options import FIXED
from tonekit.frames import PATTERN as _PATTERN
from tonekit.frames import expand, is_pattern
from tonekit.outputs import clean_leftovers
from tonekit.passes.maps import PASS_CHANNELS
from tonekit.shading import ShadeJob, run_jobs

from ._common import OneLineCommand
from ._names import Choice
from ._options import PASSES_MAP_OPTION, Assignment, Params, max_memory_option, quiet_option
from ._preset_options import (
    PresetRequest,
    bad_value,
    check_texture_budget,
    preset_options,
    resolve_preset,
)
from ._scene_options import camera_options, given_camera, light_option


def parse_frames(text: str) -> list[int]:
    """``1-240``, ``1-240:2`` (every second), ``1,5,9`` or combinations, in order."""
    frames: list[int] = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*(-?\d+)(?:\s*-\s*(-?\d+)(?:\s*:\s*(\d+))?)?\s*", part)
        if not m:
            raise bad_value("--frames", text, "expected FIRST-LAST[:STEP] or a list such as 1,5,9")
        first = int(m.group(1))
        last = int(m.group(2)) if m.group(2) is not None else first
        step = int(m.group(3) or 1)
        if last < first or step < 1:
            raise bad_value("--frames", text, "expected FIRST <= LAST and STEP >= 1")
        frames.extend(range(first, last + 1, step))
    if len(frames) != len(set(frames)):
        raise bad_value("--frames", text, "a frame is listed twice")
    return frames


class FramesText(click.ParamType):
    """``--frames``: ``FIRST-LAST[:STEP]`` or a list, checked while click parses
    (:func:`parse_frames`) and kept as typed."""

    name = "FIRST-LAST[:STEP]"

    def convert(self, value, param, ctx):
        parse_frames(str(value))
        return value


def _pass_names() -> list[str]:
    return list(PASS_CHANNELS)


def _found_frames(pattern: str) -> list[int]:
    """Frame numbers of the files that match ``pattern`` on disk."""
    folder = Path(pattern).parent
    regex = re.compile(
        "^"
        + _PATTERN.sub(r"(\\d+)", re.escape(Path(pattern).name).replace(r"\#", "#"), count=1)
        + "$"
    )
    return sorted(
        int(m.group(1)) for p in folder.glob("*") if (m := regex.match(p.name)) is not None
    )


@dataclass(frozen=True)
class ShadeRequest:
    """One ``tonekit shade``: the passes, how to read them and their camera, the preset and
    its overrides, the outputs and how to run the frames."""

    passes: str
    output: str
    preset: PresetRequest
    passes_map: str = "auto"
    channels: tuple[str, ...] = ()
    space: str | None = None
    camera_json: str | None = None
    camera: Mapping[str, Any] = field(default_factory=dict)  # name -> value (FIXED options)
    light_space: str = "world"
    aov: str | None = None
    frames: str | None = None  # --frames FIRST-LAST[:STEP] of a PASSES pattern
    skip_existing: bool = False
    workers: int = 1
    scheduler: str | None = None
    quiet: bool = False
    max_memory: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "camera", MappingProxyType(dict(self.camera)))

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> ShadeRequest:
        return cls(
            passes=params["passes_path"],
            output=params["output"],
            preset=PresetRequest.from_params(params),
            passes_map=params["passes_map"],
            channels=tuple(params["channels"]),
            space=params["space"],
            camera_json=params["camera_json"],
            camera=given_camera(params, FIXED),
            light_space=params["light_space"],
            aov=params["aov"],
            frames=params["frames_spec"],
            skip_existing=params["skip_existing"],
            workers=params["workers"],
            scheduler=params["scheduler"],
            quiet=params["quiet"],
            max_memory=params["max_memory"],
        )


@click.command(cls=OneLineCommand)
@click.argument("passes_path", metavar="PASSES", type=click.Path(dir_okay=False))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output image, or a frame pattern.",
)
@PASSES_MAP_OPTION
@click.option(
    "--channel",
    "channels",
    multiple=True,
    type=Assignment(keys=_pass_names, what="pass", metavar="PASS=CH[,CH...]"),
    help="A custom channel map, e.g. --channel normal=N.X,N.Y,N.Z --channel depth=Z.",
)
@click.option(
    "--space",
    type=Choice(["world", "camera"]),
    default=None,
    help="Space of the normal and position passes (default: the channel map's).",
)
@click.option(
    "--camera",
    "camera_json",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="CAMERA.json",
    help="The camera of the passes (when the file has none).",
)
@camera_options(FIXED, framing=False)
@preset_options
@light_option("A light in the passes' world space (dir: toward the light); repeatable.")
@click.option(
    "--light-space",
    type=Choice(["world", "view"]),
    default="world",
    show_default=True,
    help="Space of the --light vectors: the passes' world, or the camera's view axes (x right, "
    "y up, z toward the viewer).",
)
@click.option(
    "--aov",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also write tonekit's AOVs (.exr, or a pattern).",
)
@click.option(
    "--frames",
    "frames_spec",
    type=FramesText(),
    default=None,
    help="Frames of a PASSES pattern (default: the files that exist).",
)
@click.option("--skip-existing", is_flag=True, help="Skip frames whose output exists.")
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Local worker processes (dask.distributed; tonekit[cluster]).",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Send the frames to this dask.distributed scheduler.",
)
@max_memory_option
@quiet_option
def shade(**params):
    """Stylise render passes (PASSES) with an X-Toon look.

    \b
    Examples:
      tonekit shade passes.exr -o toon.png --detail depth --generator xtoon_lod
      tonekit shade spot.exr -o holo.png --preset hologram --camera spot.camera.json
      tonekit shade 'shot/p.####.exr' --frames 1-48 -o 'out/f.####.png' --workers 2
    """
    p = Params(params)
    req = ShadeRequest.from_params(p)
    p.check_all_read()
    run_shade(req)


def run_shade(req: ShadeRequest) -> None:
    """Shade the frames ``req`` asks for and write their outputs (each frame's all or none)."""
    limit = budget.max_memory(req.max_memory)
    preset = resolve_preset(req.preset)
    if req.preset.lights and req.light_space == "view":  # the preset's "camera" space: view axes
        specs = [
            {k: (list(v) if isinstance(v, tuple) else v) for k, v in spec.items() if v is not None}
            for spec in preset.light_specs
        ]
        preset = preset.override({"lights": [{**spec, "space": "camera"} for spec in specs]})
    check_texture_budget(preset, limit)

    output, aov, passes_path = req.output, req.aov, req.passes
    sequence = is_pattern(passes_path)
    if sequence:
        frames = parse_frames(req.frames) if req.frames else _found_frames(passes_path)
        if not frames:
            raise bad_value("PASSES", passes_path, "no file matches the pattern (give --frames)")
        if not is_pattern(output) or (aov is not None and not is_pattern(aov)):
            raise bad_value("-o/--output", output, "a sequence needs an output pattern (####)")
    else:
        if req.frames is not None:
            raise bad_value("--frames", req.frames, "PASSES is one file, not a frame pattern")
        frames = [None]
    # A killed run's temps of these outputs (skipped or not) go at once: one listing a folder.
    clean_leftovers([expand(p, f) if sequence else p for f in frames for p in (output, aov) if p])
    camera = {"camera_json": req.camera_json, **req.camera}
    jobs = []
    for k, frame in enumerate(frames):
        out = expand(output, frame) if sequence else output
        if req.skip_existing and Path(out).exists():
            continue
        jobs.append(
            ShadeJob(
                passes=expand(passes_path, frame) if sequence else passes_path,
                output=out,
                aov=(expand(aov, frame) if sequence else aov) if aov else None,
                index=k,
                map=req.passes_map,
                channels=req.channels,
                space=req.space,
                camera=camera,
                max_memory=limit,
            )
        )
    done = run_jobs(jobs, preset, workers=req.workers, scheduler=req.scheduler, quiet=req.quiet)
    skipped = len(frames) - len(jobs)
    tail = f" ({skipped} skipped: output exists)" if skipped else ""
    click.echo(f"wrote {done} frame(s){tail}" if sequence else f"wrote {output}")


__all__ = ["ShadeRequest", "expand", "is_pattern", "parse_frames", "run_shade", "shade"]
