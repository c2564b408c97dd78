"""``tonekit --help`` lists the commands from their table, without importing them."""

from __future__ import annotations

import importlib

from click.testing import CliRunner

from tonekit.cli import _COMMANDS, cli


def test_the_table_says_what_each_command_says():
    for name, (module, attr, summary) in _COMMANDS.items():
        command = getattr(importlib.import_module(module), attr)
        assert command.get_short_help_str(limit=1000) == summary, name


def test_help_lists_every_command_and_plugin():
    res = CliRunner().invoke(cli, ["--help"], terminal_width=200)
    assert res.exit_code == 0, res.output
    listed = res.output.split("Commands:")[1]
    for name, (_, _, summary) in _COMMANDS.items():
        assert f"{name} " in listed and summary in listed, name
    assert "gallery" in listed and "Reproduce the X^2-Toon figures" in listed
