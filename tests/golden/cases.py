"""The golden-image cases: each makes a small float image from fixed inputs.

Used by ``test_golden.py`` (compare against ``data/NAME.png``) and by
``scripts/regen_golden.py`` (rewrite those files after an intended change).
"""

from __future__ import annotations

import numpy as np

from tonekit import generators

#: name -> (maker, kind). Textures are pure NumPy (tight tolerance); renders go
#: through GL, where rasterisers may differ on edge pixels (looser tolerance).
CASES = {}


def case(name: str, kind: str):
    def deco(fn):
        CASES[name] = (fn, kind)
        return fn

    return deco


@case("texture_cel", "texture")
def _cel():
    return generators.generate("cel", (32, 64), rng=0, levels=4)


@case("texture_hatching", "texture")
def _hatching():
    return generators.generate("hatching", (64, 128), rng=1)


@case("texture_stipple", "texture")
def _stipple():
    return generators.generate("stipple", (64, 128), rng=2)


@case("texture_noise", "texture")
def _noise():
    return generators.generate("noise", (64, 128), rng=3)


def _render(model: str, tone: np.ndarray, size: int, **look) -> np.ndarray:
    from tonekit.renderer import Camera, Light, Look, Renderer, load_model, model_bounds

    meshes = load_model(model)
    direction = look.pop("direction", (0.3, 0.2, 1.0))
    cam = Camera.frame(model_bounds(meshes), direction=direction)
    with Renderer(size=(size, size)) as r:
        frame = r.render(
            meshes,
            tone,
            camera=cam,
            lights=[Light.directional((-0.5, 0.7, 0.6))],
            look=Look(**look),
        )
    return frame.color


@case("render_sphere_depth", "render")
def _sphere_depth():
    tone = generators.generate("xtoon_lod", (64, 128), rng=0)
    return _render("builtin:sphere", tone, 64, detail_source="depth")


@case("render_spot_blend", "render")
def _spot_blend():
    tone = generators.generate("self_shadow", (32, 128), rng=0)
    return _render("builtin:spot", tone, 96, blend=True, direction=(-1.0, 0.4, -1.0))


@case("render_torus_naive_alpha", "render")
def _torus_naive():
    tone = generators.generate("transparent_gradient", (32, 128), rng=0)
    return _render(
        "builtin:torus",
        tone,
        64,
        detail_source="orientation",
        alpha="naive",
        direction=(0.0, 0.8, 1.0),
    )
