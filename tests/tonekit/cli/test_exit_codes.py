"""The exit-code rule and "did you mean", on every option of every command (issue 18, section 4).

The commands and their options are read from click's own command objects (the ``tonekit``
group walked down to every sub-command, plugins and the generator commands included), not
from a list written here: a new option is checked the day it is added. The rule (README,
"Exit status"): 2 for a bad command line (an unknown command or option, an unknown name, a
malformed value), 1 for a bad input (a file the filesystem refuses, a file that is broken).
Every error is one ``Error: ...`` line, without a traceback.
"""

from __future__ import annotations

import click
import pytest
from click.testing import CliRunner

from tonekit.cli import cli
from tonekit.cli._names import NameType
from tonekit.cli._options import Assignment

#: Options whose value is free text, checked by what uses it (an address, a URL, a host
#: name): no form to get wrong while parsing. Every other option's value has a type or a
#: callback that checks it.
FREE_TEXT = {"--scheduler", "--three-url", "--host", "--allowed-host"}


def _walk(command: click.Command, path: tuple[str, ...], parent: click.Context | None):
    ctx = click.Context(command, info_name=path[-1] if path else "tonekit", parent=parent)
    yield path, command
    if isinstance(command, click.Group):
        for name in command.list_commands(ctx):
            yield from _walk(command.get_command(ctx, name), (*path, name), ctx)


COMMANDS = dict(_walk(cli, (), None))


def _ids(path: tuple[str, ...]) -> str:
    return " ".join(path) or "tonekit"


def _valued(command: click.Command) -> list[click.Parameter]:
    """The parameters that take a value (not the flags, not --help)."""
    return [
        p
        for p in command.params
        if not (isinstance(p, click.Option) and (p.is_flag or p.count)) and p.nargs == 1
    ]


def _args(path, param: click.Parameter, value: str) -> list[str]:
    if isinstance(param, click.Argument):
        return [*path, value]
    return [*path, param.opts[0], value]


def _bad_values(param: click.Parameter, tmp_path) -> list[tuple[str, int, str]]:
    """(value, expected exit status, text the one line must hold) for ``param``."""
    t = param.type
    if isinstance(t, click.Choice):
        c = str(t.choices[0])
        return [(c + "q", 2, f"did you mean {c!r}")]
    if isinstance(t, NameType):
        n = t.names()[0]
        return [(n + "q", 2, f"did you mean {n!r}")]
    if isinstance(t, click.Path):
        if not t.dir_okay:
            return [(str(tmp_path), 1, "is a directory")]
        if not t.file_okay:
            f = tmp_path / "a_file.txt"
            f.write_text("x")
            return [(str(f), 1, "is a file")]
        return []
    if isinstance(t, Assignment):
        out = [("novalue", 2, "expected")]
        if t.keys is not None:
            k = list(t.keys())[0]
            out.append((f"{k}q=1", 2, f"did you mean {k!r}"))
        return out
    assert t is not click.STRING, f"{param.opts or param.name}: free text"
    return [("not-a-value", 2, "")]


def _one_line(res, code: int, needle: str, args) -> str | None:
    """Why ``res`` breaks the rule, or None."""
    out = res.output
    if res.exit_code != code:
        return f"{args}: exit {res.exit_code}, expected {code}: {out!r}"
    if not out.startswith("Error: ") or out.count("\n") != 1 or "Traceback" in out:
        return f"{args}: not one 'Error: ...' line: {out!r}"
    if needle not in out:
        return f"{args}: {needle!r} not in {out!r}"
    return None


@pytest.mark.parametrize("path", list(COMMANDS), ids=_ids)
def test_every_value_refused_follows_the_rule(path, tmp_path, monkeypatch):
    """Each option and argument of the command, given a malformed value (a near miss of a
    name, a choice or a key for those): one line, exit 2; a path the filesystem refuses
    (a folder for a file): exit 1."""
    monkeypatch.chdir(tmp_path)
    command = COMMANDS[path]
    failures, checked = [], 0
    for param in _valued(command):
        if isinstance(param, click.Option) and param.type is click.STRING:
            assert FREE_TEXT & set(param.opts), f"{_ids(path)} {param.opts}: give it a type"
            continue
        for value, code, needle in _bad_values(param, tmp_path):
            args = _args(path, param, value)
            failures.append(_one_line(CliRunner().invoke(cli, args), code, needle, args))
            checked += 1
    failures = [f for f in failures if f]
    assert not failures, "\n".join(failures)
    if _valued(command) and not all(
        isinstance(p, click.Option) and p.type is click.STRING for p in _valued(command)
    ):
        assert checked


@pytest.mark.parametrize("path", list(COMMANDS), ids=_ids)
def test_every_misspelt_option_gets_did_you_mean(path, tmp_path, monkeypatch):
    """Each long option of the command, misspelt: exit 2, one line, and the option itself
    suggested."""
    monkeypatch.chdir(tmp_path)
    command = COMMANDS[path]
    names = {n for p in command.params for n in (*p.opts, *p.secondary_opts)}
    failures = []
    for name in sorted(n for n in names if n.startswith("--")):
        near = name + "q"
        assert near not in names
        args = [*path, near]
        failures.append(_one_line(CliRunner().invoke(cli, args), 2, f"did you mean {name!r}", args))
    failures = [f for f in failures if f]
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize(
    "path", [p for p, c in COMMANDS.items() if isinstance(c, click.Group)], ids=_ids
)
def test_every_misspelt_command_gets_did_you_mean(path):
    group = COMMANDS[path]
    ctx = click.Context(group, info_name="tonekit")
    for name in group.list_commands(ctx):
        args = [*path, name + "q"]
        failure = _one_line(CliRunner().invoke(cli, args), 2, f"did you mean {name!r}", args)
        assert failure is None, failure


@pytest.mark.parametrize(
    "path", [p for p, c in COMMANDS.items() if isinstance(c, click.Group)], ids=_ids
)
def test_a_group_without_a_command_shows_its_help(path):
    """Bad usage (exit 2), and the help as click prints it, not behind ``Error:``."""
    res = CliRunner().invoke(cli, list(path))
    assert res.exit_code == 2, res.output
    assert res.output.startswith("Usage: "), res.output


def test_the_walk_reaches_every_command():
    """The walk sees the commands the help lists, the generator commands and the plugins."""
    names = {" ".join(p) for p in COMMANDS}
    for expected in ("render", "shade", "export", "analyze", "presets show", "texture sheet"):
        assert expected in names
    assert "texture hatching" in names and "gallery" in names
    options = sum(len(_valued(c)) for c in COMMANDS.values())
    assert options > 300, options
