"""Regenerate docs/images/export_threejs.png: three.js (chromium) beside tonekit, per look.

    .venv/bin/python scripts/docs_export_figure.py

Each look is exported with ``tonekit export --target threejs --bundle-three``, drawn by the
exported page in headless chromium, and set beside ``tonekit render`` of the same scene,
with the mean absolute difference over the interior written under the pair.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images" / "export_threejs.png"
LOOKS = ("texture_blend", "xtoon_lod", "hologram")
SIZE = (256, 256)


def label(image: np.ndarray, text: str) -> np.ndarray:
    strip = np.full((22, image.shape[1], 3), 255, np.uint8)
    cv2.putText(strip, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (30, 30, 30), 1, cv2.LINE_AA)
    return np.concatenate([image[..., :3], strip.astype(np.float32) / 255.0], axis=0)


def main() -> int:
    from tonekit.renderer import Renderer

    from tonekit import io
    from tonekit.export import export_scene
    from tonekit.export.preview import frame_of
    from tonekit.presets import load_preset
    from tonekit.scene import load_scene, render_scene

    tiles = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in LOOKS:
            scene = load_scene(load_preset(name), size=SIZE)
            folder = export_scene(scene, Path(tmp) / name, target="threejs", bundle_three=True)
            web = frame_of(folder, SIZE)
            with Renderer(size=SIZE) as r:
                f = render_scene(r, scene, aovs=True)
            inside = ndimage.binary_erosion(f.aovs["coverage"] > 0.5, np.ones((3, 3), bool))
            diff = np.abs(web[..., :3] - f.color[..., :3])[inside].mean() * 255
            tiles.append(label(web, f"{name}: three.js"))
            tiles.append(label(f.color, f"tonekit render (mean diff {diff:.2f}/255)"))
            print(f"{name}: mean |three.js - tonekit| = {diff:.2f}/255 over the interior")
    io.write_image(OUT, np.clip(np.concatenate(tiles, axis=1), 0, 1))
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
