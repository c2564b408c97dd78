#version 330 core
// X-Toon uber vertex shader. Passes: PASS_DEPTH (depth pre-pass), PASS_AOV, PASS_COLOR, PASS_OIT.
// PER_VERTEX evaluates x and D here (the paper's XNA shader) instead of per pixel.
#include "common.glsl"

uniform mat4 u_view_proj;
#ifdef XT_MODEL_MATRIX
// Exports: meshes in their own space (tonekit draws world-space vertices).
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
#define XT_WORLD(p) (u_model * vec4(p, 1.0)).xyz
#define XT_WORLD_NORMAL(n) (u_normal_matrix * (n))
#else
#define XT_WORLD(p) (p)
#define XT_WORLD_NORMAL(n) (n)
#endif
in vec3 in_position;
// Same position maths in every pass: the depth pre-pass and the LEQUAL colour pass must agree.
invariant gl_Position;

#ifndef PASS_DEPTH
in vec3 in_normal;
out vec3 v_position;
out vec3 v_normal;        // geometric normal, or the shading normal when PER_VERTEX
#if defined(PASS_AOV) || defined(USE_BLEND) || defined(PATTERN_UV)
in vec2 in_uv;
out vec2 v_uv;
#endif
#ifdef USE_BLEND
in vec4 in_color;         // sRGB straight alpha (linear with XT_GLTF_INPUTS)
out vec4 v_color;         // linear straight alpha
#endif
#ifdef SHAPE_SMOOTH
in vec3 in_smooth_normal;
#define XT_SMOOTH_NORMAL in_smooth_normal
#else
#define XT_SMOOTH_NORMAL in_normal
#endif
#ifdef PER_VERTEX
#include "xtoon.glsl"
out float v_x;
out float v_D;
#elif defined(SHAPE_SMOOTH)
out vec3 v_smooth_normal;
#endif
#endif

void main() {
    vec3 P = XT_WORLD(in_position);
    gl_Position = u_view_proj * vec4(P, 1.0);
#ifndef PASS_DEPTH
    vec3 N = XT_WORLD_NORMAL(in_normal);
    v_position = P;
#if defined(PASS_AOV) || defined(USE_BLEND) || defined(PATTERN_UV)
#ifdef XT_GLTF_INPUTS
    v_uv = vec2(in_uv.x, 1.0 - in_uv.y);  // glTF's v runs down the image; tonekit's up
#else
    v_uv = in_uv;
#endif
#endif
#ifdef USE_BLEND
#ifdef XT_GLTF_INPUTS
    v_color = in_color;  // glTF's COLOR_0 is linear already
#else
    v_color = vec4(srgb_to_linear(in_color.rgb), in_color.a);
#endif
#endif
#ifdef PER_VERTEX
    float x, D;
    vec3 n_shade;
    xtoon_eval(P, N, XT_WORLD_NORMAL(XT_SMOOTH_NORMAL), x, D, n_shade);
    v_x = x;
    v_D = D;
    v_normal = n_shade;
#else
    v_normal = N;
#ifdef SHAPE_SMOOTH
    v_smooth_normal = XT_WORLD_NORMAL(in_smooth_normal);
#endif
#endif
#endif
}
