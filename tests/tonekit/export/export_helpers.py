"""Looks the export checks run, their tonekit reference renders, and the comparison.

The comparison is the issue's: RGB over covered pixels more than 1 px inside the
silhouette (coverage from tonekit's AOVs, eroded by a 3x3 square), in 1/255 units.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

#: name -> (preset, overrides[, texture time]): the looks the GLSL-based targets are checked on.
LOOKS = {
    "classic_toon": ("classic_toon", {}),
    "depth_lod": ("xtoon_lod", {}),
    # X-Toon's near-silhouette map on a transparent ramp: the model fades to nothing at
    # its silhouette (alpha front), over a dark background.
    "orientation_ghost": (
        "angle_fade",
        {
            "look.detail_source": "orientation",
            "look.params": {"r": 1.0},
            "look.background": [0.1, 0.1, 0.14, 1.0],
        },
    ),
    "texture_blend": ("texture_blend", {}),
    "hatching_tam": ("hatching_tam", {}),
    "stipple_tam_screen": ("stipple_tam", {"look.pattern_space": "screen"}),
    "light_direction": ("light_direction", {}),
    "hologram": ("hologram", {}),
    "hologram_layered": ("hologram", {"look.alpha": "layered"}),
    "outline_toon": ("classic_toon", {"look.outline": {"width": 1.5}}),
    "hologram_outline": ("hologram", {"look.outline": {"color": [0.6, 0.9, 1.0]}}),
    "half_transparent_naive": ("half_transparent", {"look.alpha": "naive"}),
    # Half way through the loop, between two frames: the frame blend of an animation.
    "dissolve_animated": ("dissolve", {}, 8.5),
}
#: The issue's bounds for a GLSL-based target, in 1/255.
MEAN_MAX, P99_MAX = 3.0, 16.0


def scene_for(name: str, size=(256, 256)):
    from tonekit.presets import load_preset
    from tonekit.scene import load_scene

    preset, changes, *time = LOOKS[name]
    chosen = load_preset(preset)
    if changes:
        chosen = chosen.override(changes)
    return load_scene(chosen, size=size, time=time[0] if time else 0.0)


def reference(scene) -> tuple[np.ndarray, np.ndarray]:
    """tonekit's own render of the scene: (H, W, 4) sRGB straight colour, (H, W) coverage."""
    from tonekit.renderer import Renderer

    from tonekit.scene import render_scene

    with Renderer(size=scene.size) as r:
        f = render_scene(r, scene, aovs=True)
    return f.color, f.aovs["coverage"] > 0.5


def interior(coverage: np.ndarray) -> np.ndarray:
    """Covered pixels more than 1 px inside the silhouette."""
    return ndimage.binary_erosion(coverage, structure=np.ones((3, 3), bool))


def seen(image: np.ndarray) -> np.ndarray:
    """RGB as a viewer sees it: straight-alpha sRGB composited over mid grey (a render with
    a transparent background is compared where it is seen, not in its hidden colours)."""
    image = np.asarray(image, dtype=np.float64)
    if image.shape[-1] < 4:
        return image
    a = image[..., 3:4]
    return image[..., :3] * a + 0.5 * (1.0 - a)


def difference(image: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> dict[str, float]:
    """Mean, 99th percentile and max of |image - ref| over ``mask``, RGB seen over grey
    (:func:`seen`), in 1/255."""
    assert image.shape[:2] == ref.shape[:2] == mask.shape, (image.shape, ref.shape, mask.shape)
    assert image.shape[-1] == ref.shape[-1] == 4, "compare with alpha"
    assert mask.sum() > 500, "too few interior pixels to compare"
    d = np.abs(seen(image) - seen(ref))[mask] * 255.0
    return {
        "mean": float(d.mean()),
        "p99": float(np.percentile(d, 99)),
        "max": float(d.max()),
        "pixels": int(mask.sum()),
    }


def side_by_side(path, *images) -> None:
    """Save images (H, W, >=3 float sRGB) next to each other, for a person to look at."""
    from tonekit import io

    io.write_image(path, np.concatenate([seen(im) for im in images], axis=1))


def record(path, name: str, stats: dict) -> None:
    """Add one look's numbers to a JSON artefact (the note's table comes from these)."""
    import json
    from pathlib import Path

    path = Path(path)
    data = json.loads(path.read_text()) if path.exists() else {}
    data[name] = stats
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
