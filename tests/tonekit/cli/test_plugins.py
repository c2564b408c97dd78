"""Sub-commands of other packages (entry points): listed, run, and a broken one isolated."""

from __future__ import annotations

import re
from importlib.metadata import EntryPoint

import pytest
from click.testing import CliRunner

from tonekit.cli import _plugins, cli


@pytest.fixture
def fake_plugins(monkeypatch):
    points = [
        EntryPoint("gallery", "tonekit.gallery.cli:gallery", _plugins.PLUGIN_GROUP),
        EntryPoint("nowhere", "no_such_module_xyz:command", _plugins.PLUGIN_GROUP),
    ]
    monkeypatch.setattr(
        _plugins, "entry_points", lambda group: [p for p in points if p.group == group]
    )
    cli.commands.pop("nowhere", None)
    yield
    cli.commands.pop("nowhere", None)


def test_plugins_are_listed_and_a_broken_one_says_so(fake_plugins):
    res = CliRunner().invoke(cli, ["--help"], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert "gallery" in res.output
    assert re.search(r"nowhere +\(cannot be loaded: ModuleNotFoundError\)", res.output)


def test_a_broken_plugin_fails_only_when_run(fake_plugins):
    res = CliRunner().invoke(cli, ["nowhere"])
    assert res.exit_code == 1
    assert isinstance(res.exception, ModuleNotFoundError)  # a bug keeps its traceback
    ok = CliRunner().invoke(cli, ["presets", "list", "--json"])
    assert ok.exit_code == 0, ok.output


def test_the_built_in_commands_do_not_read_the_plugins(monkeypatch):
    def boom(group):
        raise AssertionError("entry points read for a built-in command")

    monkeypatch.setattr(_plugins, "entry_points", boom)
    res = CliRunner().invoke(cli, ["presets", "list", "--json"])
    assert res.exit_code == 0, res.output
