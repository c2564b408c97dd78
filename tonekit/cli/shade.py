"""``tonekit shade``: X-Toon as a compositing step on another renderer's passes.

PASSES is one EXR of render passes (tonekit's ``render --aov``, Blender's view-layer EXR,
or anything a channel map describes) or a frame pattern (``shot/passes.####.exr``,
Blender's ``#``, or ``%04d``) with ``--frames``. The look comes from a preset overridden
by the same options as ``tonekit render``; the shading is :meth:`renderer.Renderer.shade`,
the same GLSL functions as the mesh renderer. Frames are independent: they run in this
process, in ``--workers N`` local processes, or on a ``dask.distributed`` cluster
(``--scheduler``), with the same bytes.
"""

from __future__ import annotations

import re
from pathlib import Path

import click

from tonekit.frames import PATTERN as _PATTERN
from tonekit.frames import expand, is_pattern

from ._common import OneLineCommand
from ._options import PASSES_MAP_OPTION, VECTOR3
from .render import _bad, parse_light, preset_options, render_preset


def parse_frames(text: str) -> list[int]:
    """``1-240``, ``1-240:2`` (every second), ``1,5,9`` or combinations, in order."""
    frames: list[int] = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*(-?\d+)(?:\s*-\s*(-?\d+)(?:\s*:\s*(\d+))?)?\s*", part)
        if not m:
            raise _bad("--frames", text, "expected FIRST-LAST[:STEP] or a list such as 1,5,9")
        first = int(m.group(1))
        last = int(m.group(2)) if m.group(2) is not None else first
        step = int(m.group(3) or 1)
        if last < first or step < 1:
            raise _bad("--frames", text, "expected FIRST <= LAST and STEP >= 1")
        frames.extend(range(first, last + 1, step))
    if len(frames) != len(set(frames)):
        raise _bad("--frames", text, "a frame is listed twice")
    return frames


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


@click.command(cls=OneLineCommand)
@click.argument("passes_path", metavar="PASSES")
@click.option("-o", "--output", required=True, help="Output image, or a frame pattern.")
@PASSES_MAP_OPTION
@click.option(
    "--channel",
    "channels",
    multiple=True,
    metavar="PASS=CH[,CH...]",
    help="A custom channel map, e.g. --channel normal=N.X,N.Y,N.Z --channel depth=Z.",
)
@click.option(
    "--space",
    type=click.Choice(["world", "camera"]),
    default=None,
    help="Space of the normal and position passes (default: the channel map's).",
)
@click.option(
    "--camera",
    "camera_json",
    default=None,
    metavar="CAMERA.json",
    help="The camera of the passes (when the file has none).",
)
@click.option("--eye", type=VECTOR3, default=None, help="Camera position X,Y,Z.")
@click.option("--target", type=VECTOR3, default=None, help="Camera target X,Y,Z.")
@click.option("--up", type=VECTOR3, default=None, help="Camera up X,Y,Z.")
@click.option(
    "--fov",
    type=click.FloatRange(1.0, 179.0),
    default=None,
    help="Vertical field of view in degrees.",
)
@click.option(
    "--preset",
    default=None,
    metavar="NAME|FILE",
    help="Start from an effect preset; every option given here overrides it.",
)
@preset_options
@click.option(
    "--light",
    "lights",
    multiple=True,
    metavar="dir:X,Y,Z[:I]|point:X,Y,Z[:I]",
    help="A light in the passes' world space (dir: toward the light); repeatable.",
)
@click.option(
    "--light-space",
    type=click.Choice(["world", "view"]),
    default="world",
    show_default=True,
    help="Space of the --light vectors: the passes' world, or the camera's view axes (x right, "
    "y up, z toward the viewer).",
)
@click.option("--aov", default=None, help="Also write tonekit's AOVs (.exr, or a pattern).")
@click.option(
    "--frames",
    "frames_spec",
    default=None,
    metavar="FIRST-LAST[:STEP]",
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
@click.option("-q", "--quiet", is_flag=True, help="No progress bar.")
def shade(passes_path, output, **opts):
    """Stylise render passes (PASSES) with an X-Toon look.

    \b
    Examples:
      tonekit shade passes.exr -o toon.png --detail depth --generator xtoon_lod
      tonekit shade spot.exr -o holo.png --preset hologram --camera spot.camera.json
      tonekit shade 'shot/p.####.exr' --frames 1-48 -o 'out/f.####.png' --workers 2
    """
    from tonekit.shading import ShadeJob, run_jobs

    passes_map, channels, space = opts.pop("passes_map"), opts.pop("channels"), opts.pop("space")
    camera_opts = {k: opts.pop(k) for k in ("camera_json", "eye", "target", "up", "fov")}
    aov, frames_spec = opts.pop("aov"), opts.pop("frames_spec")
    skip, workers, scheduler, quiet = (
        opts.pop("skip_existing"),
        opts.pop("workers"),
        opts.pop("scheduler"),
        opts.pop("quiet"),
    )
    for name in ("up_axis", "crease", "fps"):
        opts.setdefault(name, None)
    light_space = opts.pop("light_space")
    given_lights = bool(opts["lights"])
    preset = render_preset(opts.pop("preset"), opts)
    if given_lights and light_space == "view":  # the preset's "camera" space: view axes
        specs = [
            {k: (list(v) if isinstance(v, tuple) else v) for k, v in spec.items() if v is not None}
            for spec in preset.light_specs
        ]
        preset = preset.override({"lights": [{**spec, "space": "camera"} for spec in specs]})

    sequence = is_pattern(passes_path)
    if sequence:
        frames = parse_frames(frames_spec) if frames_spec else _found_frames(passes_path)
        if not frames:
            raise _bad("PASSES", passes_path, "no file matches the pattern (give --frames)")
        if not is_pattern(output) or (aov is not None and not is_pattern(aov)):
            raise _bad("-o/--output", output, "a sequence needs an output pattern (####)")
    else:
        if frames_spec is not None:
            raise _bad("--frames", frames_spec, "PASSES is one file, not a frame pattern")
        frames = [None]
    from tonekit.outputs import clean_leftovers

    # A killed run's temps of these outputs (skipped or not) go at once: one listing a folder.
    clean_leftovers([expand(p, f) if sequence else p for f in frames for p in (output, aov) if p])
    jobs = []
    for k, frame in enumerate(frames):
        out = expand(output, frame) if sequence else output
        if skip and Path(out).exists():
            continue
        jobs.append(
            ShadeJob(
                passes=expand(passes_path, frame) if sequence else passes_path,
                output=out,
                aov=(expand(aov, frame) if sequence else aov) if aov else None,
                index=k,
                map=passes_map,
                channels=tuple(channels),
                space=space,
                camera=camera_opts,
            )
        )
    done = run_jobs(jobs, preset, workers=workers, scheduler=scheduler, quiet=quiet)
    skipped = len(frames) - len(jobs)
    tail = f" ({skipped} skipped: output exists)" if skipped else ""
    click.echo(f"wrote {done} frame(s){tail}" if sequence else f"wrote {output}")
    return None


__all__ = ["expand", "is_pattern", "parse_frames", "parse_light", "shade"]
