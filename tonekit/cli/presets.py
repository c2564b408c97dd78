"""``tonekit presets``: list the shipped effect presets and show one."""

from __future__ import annotations

import json

import click
from rich.console import Console
from rich.table import Table

from tonekit.presets import PresetError, load_preset, preset_names, resolved_toml

from ._common import OneLineGroup
from ._names import PRESET


@click.group(name="presets", cls=OneLineGroup)
def presets():
    """Effect presets: texture recipe + look + lights + animation, as TOML."""


@presets.command(name="list")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def list_command(as_json):
    """List the shipped presets: name, summary and the paper figure."""
    rows, broken = [], []
    for name in preset_names():
        try:
            p = load_preset(name)
        except PresetError as exc:  # a broken shipped preset is listed, then reported
            broken.append(str(exc))
            rows.append({"name": name, "summary": "INVALID (see below)", "figure": ""})
        else:
            rows.append({"name": p.name, "summary": p.summary, "figure": p.figure})
    if as_json:
        click.echo(json.dumps(rows, indent=2))
    else:
        table = Table(title="tonekit presets")
        table.add_column("name", style="bold")
        table.add_column("summary")
        table.add_column("figure")
        for row in rows:
            table.add_row(row["name"], row["summary"], row["figure"])
        Console(width=max(Console().width, 110)).print(table)
    if broken:
        raise click.ClickException("invalid presets:\n" + "\n".join(broken))


@presets.command(name="show")
@click.argument("name", type=PRESET)
@click.option(
    "--resolved",
    is_flag=True,
    help="Print TOML with every default filled in; it can be pasted back into a preset "
    "file (keys without a value are left out).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the resolved values as JSON.")
def show_command(name, resolved, as_json):
    """Show preset NAME (a shipped name or a .toml file): its TOML text or resolved values."""
    preset = load_preset(name)
    if as_json:
        click.echo(json.dumps(preset.to_dict(), indent=2))
    elif resolved:
        click.echo(resolved_toml(preset), nl=False)
    else:
        click.echo(f"# {preset.path}")
        click.echo(preset.source.rstrip("\n"))
