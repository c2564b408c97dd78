#version 330 core
// X-Toon uber fragment shader; see xtoon.vert.glsl for the passes.
#include "common.glsl"

#ifdef PASS_DEPTH
void main() {}
#else

#include "camera.glsl"
#include "tone.glsl"
#ifdef USE_BLEND
#include "model.glsl"
#endif

in vec3 v_position;
in vec3 v_normal;
#if defined(PASS_AOV) || defined(USE_BLEND) || defined(PATTERN_UV)
in vec2 v_uv;
#endif
#ifdef USE_BLEND
in vec4 v_color;
#endif
#ifdef PER_VERTEX
in float v_x;
in float v_D;
#else
#include "xtoon.glsl"
#ifdef SHAPE_SMOOTH
in vec3 v_smooth_normal;
#define XT_SMOOTH_NORMAL v_smooth_normal
#else
#define XT_SMOOTH_NORMAL v_normal
#endif
#endif

#if defined(PASS_AOV)
uniform mat4 u_view;
layout(location = 0) out vec4 o_aov_a;  // x, D, alpha, coverage
layout(location = 1) out vec4 o_aov_b;  // view-space shading normal, depth along the view axis
layout(location = 2) out vec4 o_aov_c;  // u, v
#ifdef AOV_SCENE
uniform float u_object;
layout(location = 3) out vec4 o_aov_d;  // object index, key light's visibility
#endif
#elif defined(PASS_OIT)
uniform vec2 u_oit_depth;               // (z_near of the model, 1 / (z_far - z_near))
layout(location = 0) out vec4 o_accum;  // rgb: sum of w a c; alpha: revealage (blend multiplies)
layout(location = 1) out vec4 o_weight; // r: sum of w a
#else
layout(location = 0) out vec4 o_color;  // premultiplied linear
#endif

void main() {
    float x, D;
    vec3 n_shade;
#ifdef PER_VERTEX
    x = v_x;
    D = v_D;
    n_shade = normalize(v_normal);
#else
    xtoon_eval(v_position, v_normal, XT_SMOOTH_NORMAL, x, D, n_shade);
#endif
#if defined(PATTERN_UV)
    vec4 tone = tone_at(x, D, v_position, normalize(v_normal), v_uv);
#else
    vec4 tone = tone_at(x, D, v_position, normalize(v_normal), vec2(0.0));
#endif
    vec3 rgb = tone.rgb;
    float a = tone.a;
#ifdef USE_BLEND
    // X^2-Toon 3.1 / 3.2: multiply in linear light; alpha = tone.a * model.a.
    vec4 m = model_color(v_uv, v_color);
    rgb *= m.rgb;
    a *= m.a;
#endif

#if defined(PASS_AOV)
    o_aov_a = vec4(x, D, a, 1.0);
    o_aov_b = vec4(mat3(u_view) * n_shade, view_depth(v_position));
    o_aov_c = vec4(v_uv, 0.0, 1.0);
#ifdef AOV_SCENE
#ifdef XT_VISIBILITY
    o_aov_d = vec4(u_object, light_visibility(0, v_position, normalize(v_normal)), 0.0, 1.0);
#else
    o_aov_d = vec4(u_object, 1.0, 0.0, 1.0);
#endif
#endif
#elif defined(PASS_OIT)
    // Weighted blended OIT (McGuire & Bavoil 2013) with a gentle depth weight on the model's
    // normalised depth zn: the nearest surface weighs 11x the farthest. (Their steep weights,
    // ~1e5 across the model, would hide every layer but the front one in the colour.)
    float zn = clamp((view_depth(v_position) - u_oit_depth.x) * u_oit_depth.y, 0.0, 1.0);
    float w = 0.1 + (1.0 - zn) * (1.0 - zn);
    o_accum = vec4(rgb * a * w, a);
    o_weight = vec4(a * w, 0.0, 0.0, 0.0);
#elif defined(USE_ALPHA)
    o_color = vec4(rgb * a, a);
#else
    o_color = vec4(rgb, 1.0);
#endif
}
#endif
