"""The X-Toon program's uniforms: what each one means.

:data:`UNIFORMS` describes every uniform of ``xtoon.vert/frag.glsl`` (GLSL type, meaning,
and what makes it change), :data:`OUTPUT_UNIFORMS` those of the output pass. Their values
come from the render plan (:mod:`tonekit.renderer.plan`: fixed values and the rules of
:mod:`tonekit.renderer.rules`); the exports (:mod:`tonekit.export`) write the same values and
meanings into ``look.json``, so an engine that ports the shader gets the numbers tonekit
renders with.
"""

from __future__ import annotations

from dataclasses import dataclass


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
    "u_object": Uniform(
        "float", "AOV pass of a scene: the object's index (the AOV object)", "material"
    ),
    "u_shadow_matrices": Uniform(
        "mat4[XT_SHADOW_VIEW_COUNT]",
        "every shadow view, slot by slot: world -> shadow-map clip space (a directional "
        "light's orthographic box, a point light's six cube faces)",
        "lights",
    ),
    "u_shadow_params": Uniform(
        "vec4[XT_SHADOWS]",
        "per shadow slot: texel size (world; a point light's per unit of distance), normal "
        "offset (texels), depth bias (window depth), filter step (texels)",
        "lights",
    ),
    "u_shadow_lights": Uniform(
        "vec4[XT_SHADOWS]", "per shadow slot: its light, as u_key_light", "lights"
    ),
    "u_shadow_intensity": Uniform(
        "float[XT_SHADOWS]", "per shadow slot: its light's intensity", "lights"
    ),
    **{
        f"u_shadow_map{k}": Uniform(
            "sampler",
            f"shadow slot {k}: its depth map (compared, sampler2DShadow; a point light's six "
            "faces tiled 3 x 2)",
            "unit",
        )
        for k in range(4)
    },
}


@dataclass(frozen=True)
class ToneShape:
    """What the uniforms need of the tone texture: its frame count, and for an art map
    its (levels, rows) and texel size (width, height)."""

    frames: int = 1
    tam: tuple[int, int] | None = None
    tam_size: tuple[int, int] | None = None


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
    "u_aov_d": Uniform("sampler", "AOV pass target 3 of a scene: (object, shadow)", "unit"),
    "u_under": Uniform(
        "sampler",
        "layered alpha over other objects: the colour of the opaque, front and naive passes, "
        "premultiplied linear",
        "unit",
    ),
    "u_outline_radius": Uniform("int", "outline: neighbours searched, ceil(width) pixels", "look"),
    "u_outline_r2": Uniform("float", "outline: width^2 (+ 1e-3), the search disk", "look"),
    "u_outline_color": Uniform("vec3", "outline colour, linear", "look"),
    "u_depth_threshold": Uniform("float", "outline: relative depth jump that is an edge", "look"),
    "u_normal_cos": Uniform("float", "outline: cos of the crease angle", "look"),
}
