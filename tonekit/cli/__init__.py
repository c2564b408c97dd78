"""The ``tonekit`` command line.

Each sub-command lives in its own module and is attached here. Every error a user
can cause is one line on stderr (see :mod:`tonekit.cli._common`): user errors
(:mod:`tonekit.errors`) exit 1, usage errors 2, Ctrl-C 130; warnings are one
``warning: ...`` line. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import entry_points

import click

from tonekit import __version__

from ._common import EXIT_INTERRUPTED, QUIET_ENV, OneLineGroup, one_line_warnings, quiet_env

#: Every built-in sub-command: name -> (module, attribute), in help order. Imported when
#: first named, so ``tonekit texture`` does not pay for the renderer's imports.
_COMMANDS = {
    "texture": ("tonekit.cli.texture", "texture"),
    "render": ("tonekit.cli.render", "render"),
    "shade": ("tonekit.cli.shade", "shade"),
    "export": ("tonekit.cli.export", "export"),
    "analyze": ("tonekit.cli.analyze", "analyze"),
    "presets": ("tonekit.cli.presets", "presets"),
    "studio": ("tonekit.cli.studio", "studio"),
    "blender-passes-script": ("tonekit.cli.blender_passes", "blender_passes_script"),
}

#: Entry-point group through which other packages add sub-commands (the gallery does).
PLUGIN_GROUP = "tonekit.commands"


class _Main(OneLineGroup):
    """The top group: one-line errors and warnings, ``-q`` for the whole run, and plugins.

    Sub-commands, built-in (:data:`_COMMANDS`) and plugins (entry points in
    :data:`PLUGIN_GROUP`), are imported only when named or listed, so one command's
    imports cost nothing to the others, and a broken plugin breaks only itself.
    """

    def _plugins(self) -> dict:
        return {e.name: e for e in entry_points(group=PLUGIN_GROUP)}

    def list_commands(self, ctx):
        names = [*_COMMANDS, *sorted(self._plugins())]
        return names + sorted(set(self.commands) - set(names))

    def get_command(self, ctx, cmd_name):
        command = super().get_command(ctx, cmd_name)
        if command is None and cmd_name in _COMMANDS:
            module, attr = _COMMANDS[cmd_name]
            command = getattr(importlib.import_module(module), attr)
            self.add_command(command, name=cmd_name)
        if command is None and cmd_name in self._plugins():
            try:
                command = self._plugins()[cmd_name].load()
            except Exception as exc:  # a bug in the plugin: only running it shows the traceback
                command = _broken_plugin(cmd_name, exc)
            self.add_command(command, name=cmd_name)
        return command

    def invoke(self, ctx):
        with one_line_warnings(), quiet_env(bool(ctx.params.get("quiet"))):
            return super().invoke(ctx)


def _broken_plugin(name: str, exc: Exception) -> click.Command:
    """Stands in for a plugin whose import failed: listed in --help, re-raises when run."""

    @click.command(
        name=name,
        short_help=f"(cannot be loaded: {type(exc).__name__})",
        context_settings={"ignore_unknown_options": True, "allow_extra_args": True},
        add_help_option=False,
    )
    def broken():
        raise exc

    return broken


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="tonekit")
@click.option(
    "-q",
    "--quiet",
    is_flag=True,
    help=f"No progress bars in any command (same as {QUIET_ENV}=1).",
)
def cli(quiet):
    """Author tone-detail textures, render X-Toon images and measure them.

    Progress bars go to stderr, and only when it is a terminal.
    """


def main(argv=None):
    """Console-script entry point."""
    from tonekit.outputs import install_signal_cleanup

    install_signal_cleanup()  # SIGTERM/SIGHUP remove our temporary files, exit 128 + signum
    try:
        return cli.main(args=argv, prog_name="tonekit", standalone_mode=True)
    except KeyboardInterrupt:  # Ctrl-C outside a command (while parsing or reporting)
        click.echo("Error: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
