"""The X-Toon program's uniforms: what each one means, and their values for a frame.

:data:`UNIFORMS` describes every uniform of ``xtoon.vert/frag.glsl`` (GLSL type, meaning,
and what makes it change), and :func:`frame_uniforms` computes their values from a look,
a camera, lights and the model bounds. The renderer sets these values, and the exports
(:mod:`tonekit.export`) write the same values and meanings into ``look.json``, so an
engine that ports the shader gets the numbers tonekit renders with.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .camera import Camera, Light
from .gpu import srgb_to_linear


@dataclass(frozen=True)
class Uniform:
    """One uniform: GLSL type, meaning, and what it changes with (``camera``, ``lights``,
    ``time``, ``look`` (fixed by the look's fields and parameters), ``model`` (its bounds),
    ``texture``, ``material`` (the mesh's own), ``unit`` (a texture unit))."""

    glsl: str
    meaning: str
    changes_with: str


#: Every uniform of the X-Toon program (colour and depth passes), by name.
UNIFORMS: dict[str, Uniform] = {
    "u_view_proj": Uniform("mat4", "projection x view matrix (OpenGL clip space)", "camera"),
    "u_model": Uniform(
        "mat4",
        "model matrix (object to world); exports only, tonekit draws in world space",
        "model",
    ),
    "u_normal_matrix": Uniform(
        "mat3", "inverse transpose of the model matrix's upper 3x3 (exports only)", "model"
    ),
    "u_eye": Uniform("vec3", "world-space eye position", "camera"),
    "u_forward": Uniform("vec3", "unit look-at vector f of the camera", "camera"),
    "u_tone": Uniform("sampler", "the tone texture (or art map)", "unit"),
    "u_tone_frames": Uniform(
        "vec3", "animated tone: (frame floor(t) mod F, frame floor(t)+1 mod F, fract(t))", "time"
    ),
    "u_tone_frame_count": Uniform(
        "float", "animated tone in one image: frames F stacked top to bottom", "texture"
    ),
    "u_tam_shape": Uniform("vec2", "art map (levels L, detail rows V)", "texture"),
    "u_pattern_scale": Uniform("vec2", "art-map tiles per pattern unit, per axis", "look"),
    "u_base_texture": Uniform("sampler", "the model's base-colour texture", "unit"),
    "u_base_color": Uniform("vec4", "material colour, linear rgb and alpha", "material"),
    "u_key_light": Uniform(
        "vec4",
        "key light: xyz direction toward it (w = 0) or position (w = 1), world",
        "lights",
    ),
    "u_light_count": Uniform("int", "number of lights in u_lights", "lights"),
    "u_lights": Uniform("vec4[MAX_LIGHTS]", "every light, as u_key_light", "lights"),
    "u_light_weights": Uniform("float[MAX_LIGHTS]", "every light's intensity", "lights"),
    "u_ld_sum": Uniform(
        "vec3",
        "X^2-Toon Eq. 2: S = sum of intensity x light position (or directions)",
        "lights",
    ),
    "u_ld_count": Uniform(
        "float", "X^2-Toon Eq. 2: n = sum of intensities (0 with a directional light)", "lights"
    ),
    "u_c": Uniform("float", "constant detail D = c", "look"),
    "u_z_min": Uniform("float", "depth source: view depth of full detail", "look"),
    "u_log_r": Uniform("float", "depth source: log(z_max / z_min)", "look"),
    "u_focus": Uniform(
        "vec4",
        "focus source: (z_c - z_min, z_c + z_min, log far ratio, log near ratio)",
        "look",
    ),
    "u_exponent": Uniform("float", "exponent r (orientation, light direction) or s", "look"),
    "u_shape_amount": Uniform("float", "shape abstraction amount s", "look"),
    "u_shape_center": Uniform("vec3", "centre of the model bounds", "model"),
    "u_shape_inv_axes2": Uniform("vec3", "1 / a_i^2 for the bounds' half extents", "model"),
    "u_view": Uniform("mat4", "view matrix (AOV pass: view-space normals)", "camera"),
    "u_oit_depth": Uniform("vec2", "layered alpha: (z_near, 1 / (z_far - z_near))", "camera"),
}


@dataclass(frozen=True)
class ToneShape:
    """What the uniforms need of the tone texture: its frame count, and for an art map
    its (levels, rows) and texel size (width, height)."""

    frames: int = 1
    tam: tuple[int, int] | None = None
    tam_size: tuple[int, int] | None = None


def light_direction_uniforms(lights: Sequence[Light]) -> tuple[np.ndarray, float]:
    """(S, n) for Dir = normalize(S - n P): the O(1) form of X^2-Toon Eq. 2.

    Point lights: S = sum_i w_i L_i, n = sum_i w_i (w = intensity; all 1 gives Eq. 2
    exactly). A directional light is the limit of a point light receding to infinity
    along its direction: its term outweighs every finite one, so when any directional
    light is present S = sum_j w_j d_j over the directional lights and n = 0
    (Dir = their summed direction, the point lights drop out).
    """
    vecs = np.array([li.vector for li in lights], dtype=np.float64)
    w = np.array([li.intensity for li in lights], dtype=np.float64)
    directional = np.array([li.kind == "directional" for li in lights])
    if directional.any():
        return (vecs[directional] * w[directional, None]).sum(axis=0), 0.0
    return (vecs * w[:, None]).sum(axis=0), float(w.sum())


def pattern_tiles(look, camera: Camera, bounds, size, tam_size) -> tuple[float, float]:
    """Art-map tiles per pattern unit (uv unit, object unit, pixel) for the look's
    pattern_scale, or its automatic value (see the Look table)."""
    tam_w, tam_h = (float(v) for v in tam_size)
    scale = look.pattern_scale
    if scale is None:
        if look.pattern_space == "uv":
            scale = tam_w  # one tile per uv unit
        elif look.pattern_space == "object":  # a texel a pixel at the model's centre
            dist = float(np.dot(bounds.mean(axis=0) - np.asarray(camera.eye), camera.forward))
            scale = size[1] / (2.0 * max(dist, 1e-9) * math.tan(math.radians(camera.fov) / 2.0))
        else:
            scale = 1.0
    return (scale / tam_w, scale / tam_h)  # texels are square whatever the map's shape


def frame_uniforms(
    look,
    params,
    camera: Camera,
    lights: Sequence[Light],
    bounds: np.ndarray,
    size: tuple[int, int],
    *,
    tone: ToneShape = ToneShape(),
    time: float = 0.0,
) -> dict[str, object]:
    """The value of every uniform in :data:`UNIFORMS` (but the samplers' units and the
    per-mesh ``u_base_color``) for one frame. ``params`` is
    :func:`renderer.look.resolve_params`'s."""
    w, h = size
    view = camera.view_matrix()
    eye = np.asarray(camera.eye)
    fwd = np.asarray(camera.forward)
    u: dict[str, object] = {
        "u_view_proj": camera.projection_matrix(w / h) @ view,
        "u_view": view,
        "u_model": np.eye(4),
        "u_normal_matrix": np.eye(3),
        "u_eye": eye,
        "u_forward": fwd,
        "u_key_light": lights[0].to_vec4(),
        "u_light_count": len(lights),
        "u_lights": np.array([li.to_vec4() for li in lights]),
        "u_light_weights": np.array([li.intensity for li in lights]),
    }
    u["u_ld_sum"], u["u_ld_count"] = light_direction_uniforms(lights)
    for src in look.sources:
        u.update(src.values(params))
    centre = bounds.mean(axis=0)
    half = np.maximum((bounds[1] - bounds[0]) / 2.0, 1e-6 * max(np.ptp(bounds), 1e-12))
    u["u_shape_amount"] = look.shape_amount
    u["u_shape_center"] = centre
    u["u_shape_inv_axes2"] = 1.0 / half**2
    if tone.tam is not None:
        u["u_tam_shape"] = (float(tone.tam[0]), float(tone.tam[1]))
        u["u_pattern_scale"] = pattern_tiles(look, camera, bounds, size, tone.tam_size)
    if tone.frames > 1:
        f0 = math.floor(time)
        u["u_tone_frames"] = (f0 % tone.frames, (f0 + 1) % tone.frames, time - f0)
        u["u_tone_frame_count"] = float(tone.frames)
    corners = np.array(
        [[bounds[i, 0], bounds[j, 1], bounds[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    )
    depths = (corners - eye) @ fwd
    z0, z1 = float(depths.min()), float(depths.max())
    u["u_oit_depth"] = (z0, 1.0 / max(z1 - z0, 1e-9))
    return u


#: The output (composite) pass's uniforms, by name.
OUTPUT_UNIFORMS: dict[str, Uniform] = {
    "u_color": Uniform(
        "sampler", "the colour pass: premultiplied linear RGBA (layered: OIT target 0)", "unit"
    ),
    "u_oit_weight": Uniform("sampler", "layered alpha: OIT target 1 (r: sum of w a)", "unit"),
    "u_background": Uniform(
        "vec4", "layered alpha: the background, premultiplied linear RGBA", "look"
    ),
    "u_aov_a": Uniform("sampler", "AOV pass target 0: (x, D, alpha, coverage)", "unit"),
    "u_aov_b": Uniform(
        "sampler", "AOV pass target 1: (view-space normal, depth along the view axis)", "unit"
    ),
    "u_outline_radius": Uniform("int", "outline: neighbours searched, ceil(width) pixels", "look"),
    "u_outline_r2": Uniform("float", "outline: width^2 (+ 1e-3), the search disk", "look"),
    "u_outline_color": Uniform("vec3", "outline colour, linear", "look"),
    "u_depth_threshold": Uniform("float", "outline: relative depth jump that is an edge", "look"),
    "u_normal_cos": Uniform("float", "outline: cos of the crease angle", "look"),
}


def composite_defines(look) -> dict[str, None]:
    """The output pass's defines: weighted blended OIT's resolve, the outline."""
    d: dict[str, None] = {}
    if look.alpha == "layered":
        d["COMPOSITE_OIT"] = None
    if look.outline is not None:
        d["USE_OUTLINE"] = None
    return d


def outline_uniforms(outline) -> dict[str, object]:
    """The outline's uniforms (see :data:`OUTPUT_UNIFORMS`) for a :class:`renderer.Outline`."""
    return {
        "u_outline_radius": int(math.ceil(outline.width)),
        "u_outline_r2": outline.width**2 + 1e-3,
        "u_outline_color": srgb_to_linear(np.asarray(outline.color, dtype=np.float64)),
        "u_depth_threshold": outline.depth_threshold,
        "u_normal_cos": math.cos(math.radians(outline.normal_threshold)),
    }
