"""The ``tonekit`` command line.

Each sub-command lives in its own module and is attached here. Every error a user
can cause is one line on stderr (see :mod:`tonekit.cli._common`, where the exit-code rule
is decided): bad inputs (:mod:`tonekit.errors`, files) exit 1, a bad command line 2,
Ctrl-C 130; warnings are one ``warning: ...`` line. Anything else is a bug and keeps its
traceback. Shell completion is click's (``_TONEKIT_COMPLETE=bash_source tonekit``); the
command names complete from :data:`_COMMANDS`, without importing a command.
"""

from __future__ import annotations

import importlib
import sys

import click

from tonekit import __version__
from tonekit.outputs import install_signal_cleanup

from ._common import EXIT_INTERRUPTED, QUIET_ENV, OneLineGroup, one_line_warnings, quiet_env

#: Every built-in sub-command: name -> (module, attribute, what it does in one line), in
#: help order. Imported when first named, so ``tonekit texture`` does not pay for the
#: renderer's imports, and ``tonekit --help`` lists them without importing any (a test
#: keeps each line the first line of the command's own help).
_COMMANDS = {
    "texture": (
        "tonekit.cli.texture",
        "texture",
        "Make tone-detail textures: `tonekit texture list`, `tonekit texture NAME -o OUT`.",
    ),
    "render": (
        "tonekit.cli.render",
        "render",
        "Render MODEL (a file or builtin:NAME) with a tone texture, or a scene (SCENE.toml).",
    ),
    "shade": (
        "tonekit.cli.shade",
        "shade",
        "Stylise render passes (PASSES) with an X-Toon look.",
    ),
    "export": (
        "tonekit.cli.export",
        "export",
        "Export a look, its tone texture and MODEL for three.js, GLSL or Blender.",
    ),
    "analyze": (
        "tonekit.cli.analyze",
        "analyze",
        "Measure IMAGE: tone levels, detail, strokes, dots, alpha, AOV correlations.",
    ),
    "presets": (
        "tonekit.cli.presets",
        "presets",
        "Effect presets: texture recipe + look + lights + animation, as TOML.",
    ),
    "studio": (
        "tonekit.cli.studio",
        "studio",
        "Start the studio: author a texture, see it on a model, check it, save a preset.",
    ),
    "blender-passes-script": (
        "tonekit.cli.blender_passes",
        "blender_passes_script",
        "Print tonekit_passes.py, the Blender script that renders the passes shade reads.",
    ),
}

#: The module that finds the sub-commands other packages add (entry points): imported only
#: when a name is not a built-in command, or the commands are listed, since reading the
#: installed distributions' metadata costs more than the rest of ``tonekit --version``.
_PLUGINS = "tonekit.cli._plugins"


def _shorten(text: str, width: int) -> str:
    """``text`` cut at a word to fit ``width`` characters with "...", as click shortens a
    command's help."""
    if len(text) <= width:
        return text
    words, out = text.split(), ""
    for word in words:
        if len(out) + len(word) + 1 + 3 > width:
            break
        out = f"{out} {word}" if out else word
    return out + "..."


def _plugin_entry_points() -> dict:
    """Plugin name -> its entry point (see :mod:`tonekit.cli._plugins`)."""
    return importlib.import_module(_PLUGINS).plugins()


class _Main(OneLineGroup):
    """The top group: one-line errors and warnings, ``-q`` for the whole run, and plugins.

    Sub-commands, built-in (:data:`_COMMANDS`) and plugins (entry points in
    :data:`tonekit.cli._plugins.PLUGIN_GROUP`), are imported only when named or listed, so
    one command's imports cost nothing to the others, and a broken plugin breaks only
    itself.
    """

    def list_commands(self, ctx):
        names = [*_COMMANDS, *sorted(_plugin_entry_points())]
        return names + sorted(set(self.commands) - set(names))

    def get_command(self, ctx, cmd_name):
        command = super().get_command(ctx, cmd_name)
        if command is None and cmd_name in _COMMANDS:
            module, attr, _ = _COMMANDS[cmd_name]
            command = getattr(importlib.import_module(module), attr)
            self.add_command(command, name=cmd_name)
        if command is None and cmd_name not in _COMMANDS:
            plugin = _plugin_entry_points().get(cmd_name)
            if plugin is not None:
                command = importlib.import_module(_PLUGINS).load(plugin)
                self.add_command(command, name=cmd_name)
        return command

    def command_summary(self, ctx, name):
        if name in _COMMANDS:
            return _COMMANDS[name][2]
        return super().command_summary(ctx, name)

    def format_commands(self, ctx, formatter):
        """The command list of ``--help``: the built-in commands' lines from
        :data:`_COMMANDS` (none is imported), then each plugin's own."""
        rows = [(name, summary) for name, (_, _, summary) in _COMMANDS.items()]
        plugins = [n for n in self.list_commands(ctx) if n not in _COMMANDS]
        loaded = [(n, c) for n in plugins if (c := self.get_command(ctx, n)) and not c.hidden]
        width = formatter.width - 6 - max(len(n) for n, _ in [*rows, *loaded])
        rows += [(n, c.get_short_help_str(width)) for n, c in loaded]
        with formatter.section("Commands"):
            formatter.write_dl([(n, _shorten(text, width)) for n, text in rows])

    def invoke(self, ctx):
        with one_line_warnings(), quiet_env(bool(ctx.params.get("quiet"))):
            return super().invoke(ctx)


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
    install_signal_cleanup()  # SIGTERM/SIGHUP remove our temporary files, exit 128 + signum
    try:
        return cli.main(args=argv, prog_name="tonekit", standalone_mode=True)
    except KeyboardInterrupt:  # Ctrl-C outside a command (while parsing or reporting)
        click.echo("Error: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
