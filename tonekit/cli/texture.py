"""``tonekit texture``: list, make and contact-sheet the procedural generators.

``--tam L`` writes a generator's tonal art map (L tone levels, lightest first) instead of
its tone texture: a multi-subimage TIFF/EXR, one subimage a level (:func:`tonekit.io.write_tam`);
``--detail-rows V`` with it writes the drawn mip chain with V detail rows
(:func:`tonekit.io.write_art_maps`). ``--set`` then takes the TAM's own parameters.

Long work draws a progress bar on stderr when it is a terminal (frames of ``--frames``,
relaxation iterations of ``stipple``, one tick per generator for ``sheet``); ``-q`` or
``TONEKIT_QUIET=1`` silences it. Errors name the option (``-o/--output``, ``--frames``).
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import click
import numpy as np
from rich.console import Console
from rich.table import Table

from tonekit import budget, generators, io
from tonekit.outputs import Outputs
from tonekit.progress import enabled as progress_enabled
from tonekit.progress import progress

from ._common import OneLineCommand, OneLineGroup, option_errors
from ._names import Choice
from ._options import (
    SIZE,
    Assignment,
    max_memory_option,
    parse_generator_sets,
    quiet_option,
    refused_as_usage,
    split_assignment,
)
from ._texture_options import (
    OPTION_NAMES,
    sequence_extensions,
    single_extensions,
    tam_extensions,
)

_RESERVED = ("list", "sheet")
#: Sub-commands in modules of their own, imported when named (``sheet`` brings OpenCV for
#: its labels): name -> (module, attribute).
_SUBCOMMANDS = {"sheet": ("tonekit.cli.texture_sheet", "sheet")}


def parse_tam_sets(gen, assignments, option: str = "--set") -> dict:
    """Parse ``--set key=value`` for a generator's TAM through its
    :class:`~tonekit.generators.TamSpec`."""
    params = {}
    for text in assignments:
        key, value = split_assignment(text, option)
        if key == "levels":
            raise click.UsageError(f"{option}: a TAM's levels are set with --tam L, not {text!r}")
        with refused_as_usage(option):
            params[key] = gen.tam.param(key, owner=f"{gen.name} TAM").parse(value)
    return params


def _set_keys(gen, ctx) -> list[str]:
    """What ``tonekit texture NAME --set`` takes, for completion: the generator's
    parameters, or its TAM's with ``--tam`` (``levels`` is ``--tam`` itself)."""
    if ctx.params.get("tam") is not None and gen.tam is not None:
        return [p.name for p in gen.tam.params if p.name != "levels"]
    return [p.name for p in gen.params]


def _option_error(option: str, reason: str) -> click.UsageError:
    """A descriptor's refusal of an option's value, as the one-line usage error."""
    return click.UsageError(f"{option}: {reason}")


def _check_tam_options(name: str, tam, detail_rows, frames, output) -> None:
    """One-line usage errors for ``--tam`` / ``--detail-rows`` before any work."""
    if tam is None:
        if detail_rows is not None:
            raise click.UsageError("--detail-rows: applies to a TAM only; add --tam L")
        return
    if generators.get(name).tam is None:
        raise click.UsageError(
            f"--tam: generator {name!r} makes no TAM; generators with a TAM: "
            f"{', '.join(generators.tam_names())}"
        )
    generators.TAM_LEVELS.check(tam, where="--tam", error=_option_error)
    if frames is not None:
        raise click.UsageError("--frames: a TAM is not animated; drop --frames or --tam")
    if Path(output).suffix.lower() not in io.TAM_EXTENSIONS:
        raise click.UsageError(
            f"-o/--output: a TAM (--tam) is written as {', '.join(tam_extensions())} "
            f"(one subimage a level), got '{output}'"
        )


def detail_at_bottom(texture: np.ndarray) -> np.ndarray:
    """Flip the detail axis: row 0 (full detail) becomes the last row, for every frame.

    >>> t = np.arange(3, dtype=np.float32).reshape(3, 1, 1) * np.ones((1, 2, 4), np.float32)
    >>> detail_at_bottom(t)[:, 0, 0].tolist()
    [2.0, 1.0, 0.0]
    """
    return np.ascontiguousarray(np.flip(texture, axis=-3))


def _reporter(bar):
    """``progress(done, total)`` callback for a generator, driving ``bar``."""

    def report(done: int, total: int) -> None:
        if bar.total != total:
            bar.reset(total=total)
        bar.update(done - bar.n)

    return report


def _generator_command(name: str) -> click.Command:
    gen = generators.get(name)
    # "\b" keeps click from re-wrapping the parameter table into one paragraph.
    lines = ["\b", "Parameters (set with --set key=value):"]
    for p in gen.params:
        rng = p.describe_range()
        lines.append(f"  {p.name} ({p.kind}{', ' + rng if rng else ''}; default {p.default!r})")
        lines.append(f"      {p.doc}")
    if gen.tam is not None:
        lines += ["", "\b", f"TAM parameters (with --tam L; --set key=value): {gen.tam.summary}"]
        for p in gen.tam.params:
            rng = p.describe_range()
            lines.append(f"  {p.name} ({p.kind}{', ' + rng if rng else ''}; default {p.default!r})")
            lines.append(f"      {p.doc}")
    help_text = gen.summary + "\n\n" + "\n".join(lines)

    @click.command(name=name, cls=OneLineCommand, help=help_text, short_help=gen.summary)
    @click.option(
        "--size",
        "size",
        type=SIZE,
        default="256x128",
        show_default=True,
        help="Texture size WIDTHxHEIGHT.",
    )
    @click.option(
        "--seed",
        type=click.IntRange(min=0),
        default=0,
        show_default=True,
        help="Random seed (same seed, same bytes).",
    )
    @click.option(
        "--set",
        "sets",
        multiple=True,
        type=Assignment(complete=lambda ctx: _set_keys(gen, ctx)),
        help="Set a generator parameter; repeatable.",
    )
    @click.option(
        "--frames",
        type=click.IntRange(min=1),
        default=None,
        help="Write an animated texture of F frames (GIF, multi-frame TIFF/EXR, MP4).",
    )
    @click.option(
        "--fps",
        type=click.FloatRange(min=0, min_open=True, max=240),
        default=12.0,
        show_default=True,
        help="Frame rate of an animated output.",
    )
    @click.option(
        "--tam",
        "tam",
        type=int,
        default=None,
        metavar="L",
        help="Write the generator's tonal art map of L levels "
        f"({generators.TAM_LEVELS.expected()}) instead, one "
        f"subimage a level, lightest first ({' '.join(tam_extensions())}); generators with "
        f"a TAM: {', '.join(generators.tam_names())}.",
    )
    @click.option(
        "--detail-rows",
        "detail_rows",
        type=int,
        default=None,
        metavar="V",
        help="With --tam: write the drawn mip chain (art maps) with V detail rows "
        f"({generators.TAM_DETAIL_ROWS.expected()}), row v at D = 1 - v/(V-1), one subimage "
        "per (mip, row, level).",
    )
    @click.option(
        "--bit-depth",
        type=Choice(["8", "16", "half", "float"]),
        default=None,
        help="Storage depth (format default when omitted).",
    )
    @click.option(
        "--detail-at",
        type=Choice(["top", "bottom"]),
        default="top",
        show_default=True,
        help="Row of the file that holds full detail: top (tonekit, the paper's Fig. 2) or "
        "bottom (jot-lib and the X-Toon authors' code).",
    )
    @click.option(
        "-o",
        "--output",
        type=click.Path(dir_okay=False),
        required=True,
        help=f"Output file: {' '.join(single_extensions())} "
        f"({' '.join(sequence_extensions())} with --frames; "
        f"{' '.join(tam_extensions())} with --tam).",
    )
    @max_memory_option
    @quiet_option
    def command(
        size,
        seed,
        sets,
        frames,
        fps,
        tam,
        detail_rows,
        bit_depth,
        detail_at,
        output,
        max_memory,
        quiet,
    ):
        _check_tam_options(name, tam, detail_rows, frames, output)
        if tam is not None:
            _write_tam(
                gen, size, seed, sets, tam, detail_rows, bit_depth, detail_at, output, max_memory
            )
            return
        formats = single_extensions() if frames is None else sequence_extensions()
        outs = Outputs()
        target = outs.add(output, option="-o/--output", formats=formats)
        params = parse_generator_sets(gen, sets)
        if frames is not None and not gen.animated:
            animated = ", ".join(g.name for g in generators.all_generators() if g.animated)
            raise click.UsageError(
                f"--frames: generator {name!r} is not animated; animated generators: {animated}"
            )
        w, h = size
        budget.check_memory(
            budget.texture_bytes((h, w), frames=frames),
            what=f"texture {name} {budget.describe((h, w), frames=frames)}",
            limit=max_memory,
        )
        depth = int(bit_depth) if bit_depth in ("8", "16") else bit_depth
        desc = f"{name} {w}x{h}" + (f", {frames} frames" if frames else "")
        with (
            option_errors(OPTION_NAMES),
            progress(total=None, desc=desc, quiet=quiet) as bar,
            outs.commit(),
        ):
            report = _reporter(bar) if progress_enabled(quiet=quiet) else None
            tex = gen((h, w), rng=seed, frames=frames, progress=report, **params)
            if detail_at == "bottom":
                tex = detail_at_bottom(tex)
            bar.set_postfix_str(f"writing {target.name}")
            if frames is None:
                io.write_image(outs.stage(target), tex, bit_depth=depth)
            else:
                io.write_frames(outs.stage(target), tex, fps=fps, bit_depth=depth)
        detail = ", full detail at the bottom" if detail_at == "bottom" else ""
        click.echo(f"wrote {output} ({w}x{h}{f', {frames} frames' if frames else ''}{detail})")

    return command


def _write_tam(gen, size, seed, sets, levels, detail_rows, bit_depth, detail_at, output, limit):
    """``tonekit texture NAME --tam L [--detail-rows V]``: the TAM (or its art maps) to ``-o``."""
    outs = Outputs()
    target = outs.add(output, option="-o/--output", formats=tam_extensions())
    params = parse_tam_sets(gen, sets)
    w, h = size
    if detail_rows is None:
        need = budget.texture_bytes((h, w), levels=levels)
        what = f"TAM {gen.name} {budget.describe((h, w), levels=levels)}"
    else:
        generators.TAM_DETAIL_ROWS.check(detail_rows, where="--detail-rows", error=_option_error)
        base = budget.texture_bytes((h, w), frames=detail_rows, levels=levels)
        need = base + base // 3  # the mip chain adds at most a third
        what = (
            f"art maps {gen.name} {detail_rows} detail rows x "
            f"{budget.describe((h, w), levels=levels)} and their mips"
        )
    budget.check_memory(need, what=what, limit=limit)
    depth = int(bit_depth) if bit_depth in ("8", "16") else bit_depth
    with option_errors(OPTION_NAMES), outs.commit():
        if detail_rows is None:
            data = generators.make_tam(gen.name, (h, w), levels=levels, rng=seed, **params)
            if detail_at == "bottom":
                data = detail_at_bottom(data)
            io.write_tam(outs.stage(target), data, bit_depth=depth)
        else:
            maps = generators.make_art_maps(
                gen.name, (h, w), levels=levels, detail_rows=detail_rows, rng=seed, **params
            )
            if detail_at == "bottom":
                maps = [detail_at_bottom(m) for m in maps]
            io.write_art_maps(outs.stage(target), maps, bit_depth=depth)
    detail = ", full detail at the bottom" if detail_at == "bottom" else ""
    if detail_rows is None:
        click.echo(f"wrote {output} ({gen.name} TAM, {levels} levels of {w}x{h}{detail})")
    else:
        mips = len(maps)
        click.echo(
            f"wrote {output} ({gen.name} art maps, {mips} mips x {detail_rows} detail rows x "
            f"{levels} levels, {w}x{h} at mip 0{detail})"
        )


class _TextureGroup(OneLineGroup):
    """Sub-commands: ``list``, ``sheet`` and one per registered generator."""

    def list_commands(self, ctx):
        return list(_RESERVED) + generators.names()

    def get_command(self, ctx, name):
        if name in self.commands:
            return self.commands[name]
        if name in _SUBCOMMANDS:
            module, attr = _SUBCOMMANDS[name]
            command = getattr(importlib.import_module(module), attr)
            self.add_command(command, name=name)
            return command
        if name in generators.names():
            return _generator_command(name)
        return None

    unknown_what = "generator or command"


@click.group(cls=_TextureGroup)
def texture():
    """Make tone-detail textures: `tonekit texture list`, `tonekit texture NAME -o OUT`."""


@texture.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def list_generators(as_json):
    """List the generators and their parameters."""
    if as_json:
        click.echo(json.dumps(generators.generators_json(), indent=2))
        return
    gens = generators.all_generators()
    table = Table(title="tonekit generators", show_lines=True)
    table.add_column("name", style="bold")
    table.add_column("category")
    table.add_column("summary")
    table.add_column("parameters (default)")
    for g in gens:
        params = ", ".join(f"{p.name}={p.default!r}" for p in g.params)
        name = g.name + (" [animated]" if g.animated else "") + (" [TAM]" if g.tam else "")
        summary = g.summary + (f"\nTAM (--tam L): {g.tam.summary}" if g.tam else "")
        table.add_row(name, g.category, summary, params)
    console = Console(width=160)
    console.print(table)
    console.print(
        "[TAM]: also makes a tonal art map (tonekit texture NAME --tam L -o tam.tif): "
        + ", ".join(generators.tam_names()),
        markup=False,
        highlight=False,
    )
