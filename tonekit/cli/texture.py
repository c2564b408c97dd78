"""``tonekit texture``: list, make and contact-sheet the procedural generators."""

from __future__ import annotations

import json

import click
from rich.console import Console
from rich.table import Table

import generators
from generators._registry import unknown_message
from tonekit import io

from ._options import SIZE, parse_generator_sets

_RESERVED = ("list", "sheet")


def _generator_command(name: str) -> click.Command:
    gen = generators.get(name)
    # "\b" keeps click from re-wrapping the parameter table into one paragraph.
    lines = ["\b", "Parameters (set with --set key=value):"]
    for p in gen.params:
        rng = p.describe_range()
        lines.append(f"  {p.name} ({p.kind}{', ' + rng if rng else ''}; default {p.default!r})")
        lines.append(f"      {p.doc}")
    help_text = gen.summary + "\n\n" + "\n".join(lines)

    @click.command(name=name, help=help_text, short_help=gen.summary)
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
        metavar="KEY=VALUE",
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
        "--bit-depth",
        type=click.Choice(["8", "16", "half", "float"]),
        default=None,
        help="Storage depth (format default when omitted).",
    )
    @click.option(
        "-o",
        "--output",
        type=click.Path(dir_okay=False),
        required=True,
        help="Output file: .png .tif .exr .webp (.gif/.mp4 for --frames).",
    )
    def command(size, seed, sets, frames, fps, bit_depth, output):
        params = parse_generator_sets(gen, sets)
        w, h = size
        tex = gen((h, w), rng=seed, frames=frames, **params)
        depth = int(bit_depth) if bit_depth in ("8", "16") else bit_depth
        if frames is None:
            io.write_image(output, tex, bit_depth=depth)
        else:
            io.write_frames(output, tex, fps=fps, bit_depth=depth)
        click.echo(f"wrote {output} ({w}x{h}{f', {frames} frames' if frames else ''})")

    return command


class _TextureGroup(click.Group):
    """Sub-commands: ``list``, ``sheet`` and one per registered generator."""

    def list_commands(self, ctx):
        return list(_RESERVED) + generators.names()

    def get_command(self, ctx, name):
        if name in self.commands:
            return self.commands[name]
        if name in generators.names():
            return _generator_command(name)
        return None

    def resolve_command(self, ctx, args):
        name = args[0] if args else None
        if name and not name.startswith("-") and self.get_command(ctx, name) is None:
            valid = list(_RESERVED) + generators.names()
            raise click.UsageError(unknown_message("generator or command", name, valid), ctx)
        return super().resolve_command(ctx, args)


@click.group(cls=_TextureGroup)
def texture():
    """Make tone-detail textures: `tonekit texture list`, `tonekit texture NAME -o OUT`."""


@texture.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def list_generators(as_json):
    """List the generators and their parameters."""
    gens = generators.all_generators()
    if as_json:
        click.echo(json.dumps([g.to_json() for g in gens], indent=2))
        return
    table = Table(title="tonekit generators", show_lines=True)
    table.add_column("name", style="bold")
    table.add_column("category")
    table.add_column("summary")
    table.add_column("parameters (default)")
    for g in gens:
        params = ", ".join(f"{p.name}={p.default!r}" for p in g.params)
        name = g.name + (" [animated]" if g.animated else "")
        table.add_row(name, g.category, g.summary, params)
    Console(width=160).print(table)


@texture.command("sheet")
@click.option(
    "--size",
    type=SIZE,
    default="256x128",
    show_default=True,
    help="Size of each texture WIDTHxHEIGHT.",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.option("--columns", type=click.IntRange(min=1, max=16), default=4, show_default=True)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output image (.png recommended).",
)
def sheet(size, seed, columns, output):
    """Write a labelled contact sheet of every generator at its defaults."""
    from tonekit.sheet import generator_sheet

    w, h = size
    image = generator_sheet(shape=(h, w), seed=seed, columns=columns)
    io.write_image(output, image)
    click.echo(f"wrote {output} ({len(generators.names())} generators)")
