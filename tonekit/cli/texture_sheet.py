"""``tonekit texture sheet``: a labelled contact sheet of every generator, then TAM levels.

A module of its own, so that ``tonekit texture`` and ``tonekit --help`` do not import
OpenCV (which draws the sheet's labels).
"""

from __future__ import annotations

import click

from tonekit import budget, generators, io
from tonekit.outputs import Outputs
from tonekit.sheet import generator_sheet, sheet_bytes

from ._common import OneLineCommand, option_errors
from ._options import SIZE, max_memory_option, quiet_option
from ._texture_options import OPTION_NAMES, single_extensions


@click.command("sheet", cls=OneLineCommand)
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
    help=f"Output image: {' '.join(single_extensions())} (.png recommended).",
)
@max_memory_option
@quiet_option
def sheet(size, seed, columns, output, max_memory, quiet):
    """Write a labelled contact sheet of every generator at its defaults, then TAM levels.

    Below the grid, one row per generator with a TAM shows its 6 levels (L0 lightest).
    """
    outs = Outputs()
    target = outs.add(output, option="-o/--output", formats=single_extensions())
    w, h = size
    budget.check_memory(
        sheet_bytes(
            len(generators.names()), shape=(h, w), columns=columns, tams=len(generators.tam_names())
        ),
        what=f"contact sheet of {len(generators.names())} textures of {w}x{h}",
        limit=max_memory,
    )
    with option_errors(OPTION_NAMES), outs.commit():
        image = generator_sheet(shape=(h, w), seed=seed, columns=columns, quiet=quiet)
        io.write_image(outs.stage(target), image)
    n_tams = len(generators.tam_names())
    click.echo(f"wrote {output} ({len(generators.names())} generators, {n_tams} TAM rows)")
