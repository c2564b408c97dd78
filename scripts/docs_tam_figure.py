"""Regenerate docs/images/tam_vs_tone.png: X-Toon's tone-space marks beside tonal art maps.

    .venv/bin/python scripts/docs_tam_figure.py

The README's figure of its tonal-art-map section: the bunny under the ``hatching`` and
``stipple`` presets (their textures looked up in tone space by (x, D)), each followed by the
same generator as an object-space tonal art map (``hatching_tam``, ``stipple_tam``), every
preset at its own settings and default framing, composited over white paper.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images" / "tam_vs_tone.png"
PRESETS = ("hatching", "hatching_tam", "stipple", "stipple_tam")
SIZE = (384, 384)
MODEL = "builtin:bunny"


def main() -> int:
    from tonekit.renderer import Renderer

    from tonekit import io
    from tonekit.presets import load_preset
    from tonekit.scene import load_scene, render_scene

    tiles = []
    with Renderer(size=SIZE) as renderer:
        for name in PRESETS:
            scene = load_scene(load_preset(name), model=MODEL, size=SIZE)
            c = render_scene(renderer, scene).color  # sRGB, straight alpha
            tiles.append(c[..., :3] * c[..., 3:4] + (1.0 - c[..., 3:4]))  # over white
    io.write_image(OUT, np.clip(np.concatenate(tiles, axis=1), 0.0, 1.0))
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
