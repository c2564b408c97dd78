"""Sub-commands that other packages add to ``tonekit``, through the entry-point group
:data:`PLUGIN_GROUP` (the gallery adds ``tonekit gallery``).

Its own module, imported by :mod:`tonekit.cli` only when a command name is not built in or
the commands are listed: :mod:`importlib.metadata` reads every installed distribution's
metadata, which costs more than the rest of ``tonekit --version``.
"""

from __future__ import annotations

from importlib.metadata import EntryPoint, entry_points

import click

#: Entry-point group through which other packages add sub-commands (the gallery does).
PLUGIN_GROUP = "tonekit.commands"


def plugins() -> dict[str, EntryPoint]:
    """Plugin name -> its entry point."""
    return {e.name: e for e in entry_points(group=PLUGIN_GROUP)}


def load(plugin: EntryPoint) -> click.Command:
    """The plugin's command; one that cannot be imported stands in as a command that shows
    the error when run (so a broken plugin breaks only itself)."""
    try:
        return plugin.load()
    except Exception as exc:  # a bug in the plugin: only running it shows the traceback
        return _broken_plugin(plugin.name, exc)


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
