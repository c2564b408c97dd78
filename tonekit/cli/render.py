"""``tonekit render`` (being written)."""

import click


@click.command()
def render():
    """Render a model with a tone texture (being written)."""
    raise click.ClickException("tonekit render is not available yet")
