"""``tonekit gallery``: render and check every paper figure.

The gallery imports tonekit, never the reverse: this command reaches the
``tonekit`` CLI as a plug-in, through the ``tonekit.commands`` entry point
declared in pyproject.toml.
"""

from __future__ import annotations

import click

from tonekit import gallery as _gallery
from tonekit.cli._names import NameList
from tonekit.cli._options import quiet_option
from tonekit.errors import user_error_types

#: ``--only``: figure ids of the gallery, each checked with "did you mean" (exit 2). The
#: names are read when needed (the lazy package imports the scene module then): ``tonekit
#: --help`` lists this command without importing what figures need.
FIGURES = NameList("figure", lambda: _gallery.scene_names(), metavar="FIGS")


@click.command(name="gallery")
@click.option(
    "--out",
    "out",
    type=click.Path(file_okay=False),
    default="out/gallery",
    show_default=True,
    help="Output folder (images, textures, metrics.json, table1.md, index.html).",
)
@click.option(
    "--only",
    type=FIGURES,
    default=None,
    help="Comma-separated figure ids, e.g. fig12,fig19 (default: every figure).",
)
@click.option(
    "--size",
    type=click.IntRange(16, 4096),
    default=None,
    help="Image side in pixels (default: the gallery's default size).",
)
@click.option(
    "--table1/--no-table1",
    default=True,
    show_default=True,
    help="Measure Table 1 (FPS of each method vs base X-Toon).",
)
@quiet_option
def gallery(out, only, size, table1, quiet):
    """Reproduce the X^2-Toon figures, measure each one's signature, write an HTML index.

    Exit status 1 when a figure's signature fails its documented expectation.
    """
    try:
        summary = _gallery.run_gallery(
            out=out, only=only, size=size, table1=table1, progress=not quiet
        )
    except user_error_types() as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(summary.text())
    if not summary.passed:
        raise click.exceptions.Exit(1)
