"""``tonekit analyze`` (being written)."""

import click


@click.command()
def analyze():
    """Measure the stylisation of an image or render (being written)."""
    raise click.ClickException("tonekit analyze is not available yet")
