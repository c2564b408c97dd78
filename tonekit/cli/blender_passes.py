"""``tonekit blender-passes-script``: print the Blender-side script that renders passes.

The script (:data:`tonekit.passes.BLENDER_SCRIPT`) runs in Blender, or with Blender as a
Python module, on a .blend: it enables the passes ``tonekit shade`` reads, renders them
frame by frame into multilayer EXRs and writes the camera of each frame beside it, so
that ``tonekit shade 'passes/shot.####.exr'`` needs no camera flag.
"""

from __future__ import annotations

import click

from tonekit.passes import blender_script_text

from ._common import OneLineCommand


@click.command(name="blender-passes-script", cls=OneLineCommand)
def blender_passes_script():
    """Print tonekit_passes.py, the Blender script that renders the passes shade reads.

    \b
    Examples:
      tonekit blender-passes-script > tonekit_passes.py
      blender -b shot.blend --python tonekit_passes.py -- 'passes/shot.####.exr'
      python -c "$(tonekit blender-passes-script)" shot.blend 'passes/shot.####.exr'
      tonekit shade 'passes/shot.####.exr' -o 'toon/shot.####.png'
    """
    click.echo(blender_script_text(), nl=False)
