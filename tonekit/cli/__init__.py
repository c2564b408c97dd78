"""The ``tonekit`` command line.

Each sub-command lives in its own module and is attached here. User errors
(see :mod:`tonekit.errors`) become one line on stderr and exit status 1;
anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import entry_points

import click

from tonekit import __version__

#: (module, attribute) of every sub-command, in help order.
_COMMANDS = [
    ("tonekit.cli.texture", "texture"),
    ("tonekit.cli.render", "render"),
    ("tonekit.cli.analyze", "analyze"),
    ("tonekit.cli.presets", "presets"),
]

#: Entry-point group through which other packages add sub-commands (the gallery does).
PLUGIN_GROUP = "tonekit.commands"


class _Main(click.Group):
    def invoke(self, ctx):
        from tonekit.errors import user_error_types

        try:
            return super().invoke(ctx)
        except user_error_types() as exc:
            raise click.ClickException(str(exc)) from None


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="tonekit")
def cli():
    """Author tone-detail textures, render X-Toon images and measure them."""


for _module, _attr in _COMMANDS:
    cli.add_command(getattr(importlib.import_module(_module), _attr))
for _entry in sorted(entry_points(group=PLUGIN_GROUP), key=lambda e: e.name):
    cli.add_command(_entry.load(), name=_entry.name)


def main(argv=None):
    """Console-script entry point."""
    try:
        return cli.main(args=argv, prog_name="tonekit", standalone_mode=True)
    except KeyboardInterrupt:
        click.echo("tonekit: interrupted", err=True)
        sys.exit(130)
