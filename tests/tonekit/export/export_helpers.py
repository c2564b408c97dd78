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


# ------------------------------------------------------------------------------ scenes
#: name -> scene file text: the scenes the export checks run (each object its own look).
SCENES = {
    # Spot (X-Toon depth LOD), the bunny (object-space hatching, a tonal art map) and a cel
    # ground, moved, turned and scaled; a directional key light casting shadows.
    "spot_bunny": """
[scene]
summary = "Spot and the bunny on a ground, each with its own look, casting shadows"
[camera]
eye = [-1.5, 2.4, -4.5]
target = [0.0, 0.35, 0.0]
[[objects]]
name = "spot"
model = "builtin:spot"
preset = "xtoon_lod"
translate = [-0.8, 0.737, 0.4]
rotate_deg = [0.0, 20.0, 0.0]
[[objects]]
name = "bunny"
model = "builtin:bunny"
preset = "hatching_tam"
translate = [0.9, -0.2, -0.3]
rotate_deg = [0.0, 160.0, 0.0]
scale = 6.0
[[objects]]
name = "ground"
model = "builtin:plane"
preset = "classic_toon"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 3.0
[[lights]]
direction = [0.9, 1.1, -0.5]
shadows = true
[render]
size = [256, 256]
shadow_map_size = 1024
""",
    # A point light's cube-face shadows and a directional one's, both lights summed by one
    # object's tone (lambert_sum); a dissolving sphere (alpha front) over a naive one.
    "point_front": """
[scene]
summary = "two shadow-casting lights, alpha front and naive across objects"
[camera]
eye = [0.0, 2.4, 4.2]
target = [0.0, 0.4, 0.0]
[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "dissolve"
translate = [-0.7, 0.6, 0.0]
scale = 0.5
[[objects]]
name = "torus"
model = "builtin:torus"
preset = "half_transparent"
translate = [0.8, 0.5, 0.2]
rotate_deg = [60.0, 0.0, 0.0]
scale = 0.6
[objects.look]
alpha = "naive"
[[objects]]
name = "ground"
model = "builtin:plane"
preset = "classic_toon"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.2
[objects.look]
x_source = "lambert_sum"
[[lights]]
kind = "point"
position = [0.3, 2.2, 0.8]
space = "world"
shadows = true
[[lights]]
direction = [0.8, 1.0, -0.3]
intensity = 0.5
shadows = true
[render]
size = [256, 192]
shadow_map_size = 1024
time = 6.0
""",
}


def loaded_scene(name: str, size=None):
    """The scene ``name`` of :data:`SCENES`, loaded."""
    from tonekit.scenes import SceneFile

    return SceneFile.from_text(SCENES[name]).load(size=size)


def scene_reference(loaded) -> tuple[np.ndarray, np.ndarray]:
    """tonekit's render of a loaded scene: (H, W, 4) sRGB straight colour, (H, W) coverage."""
    from tonekit.renderer import Renderer

    with Renderer(size=loaded.size) as r:
        f = loaded.render(r, aovs=True)
    return f.color, f.aovs["coverage"] > 0.5
