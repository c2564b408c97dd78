#version 330 core
// Deferred X-Toon: shade G-buffer passes (another renderer's, or tonekit's own AOVs) with the
// same x and D functions as the mesh pass (xtoon.glsl), one full-screen triangle.
// Writes the colour (premultiplied linear, over the background) and the AOVs in the mesh
// pass's layout, so the composite pass (outline, sRGB) is shared too; with GB_DIRECT (no
// outline to draw) it writes the final straight-alpha sRGB colour itself, one pass fewer
// (the AOV outputs go nowhere unless the renderer attached their targets).
// The passes are uploaded as stored (row 0 = top of the image), so rows are fetched flipped.
#include "common.glsl"
#include "camera.glsl"
#include "tone.glsl"
#include "xtoon.glsl"

uniform sampler2D u_gb_normal;    // xyz: world normal (any length)
uniform sampler2D u_gb_coverage;  // r: coverage
#if defined(GB_DEPTH)
uniform sampler2D u_gb_depth;     // r: planar depth along the view axis (silhouettes filled)
uniform vec3 u_ray_x;             // camera right * tan(fov / 2) * aspect
uniform vec3 u_ray_y;             // camera up * tan(fov / 2)
#elif defined(GB_POSITION)
uniform sampler2D u_gb_position;  // xyz: world position of the surface (un-mixed)
#endif
#ifdef GB_UV
uniform sampler2D u_gb_uv;        // xy: texture coordinates
#endif
#ifdef USE_BLEND
uniform sampler2D u_gb_diffuse;   // linear straight-alpha diffuse colour
#endif
#ifdef GB_SHADOW
uniform sampler2D u_gb_shadow;    // r: the key light's visibility (1 lit, 0 blocked)
#endif
uniform mat4 u_view;
uniform vec4 u_background;        // premultiplied linear

layout(location = 0) out vec4 o_color;  // premultiplied linear over the background; GB_DIRECT: sRGB straight
layout(location = 1) out vec4 o_aov_a;  // x, D, alpha, coverage
layout(location = 2) out vec4 o_aov_b;  // view-space normal, depth along the view axis
layout(location = 3) out vec4 o_aov_c;  // u, v

vec4 emit(vec4 premult) {
#ifdef GB_DIRECT
    float a = clamp(premult.a, 0.0, 1.0);  // as the composite pass does it
    return vec4(linear_to_srgb(a > 0.0 ? premult.rgb / a : vec3(0.0)), a);
#else
    return premult;
#endif
}

void main() {
    ivec2 size = textureSize(u_gb_normal, 0);
#ifdef READBACK_TOP_FIRST
    // Read back by glReadPixels (bottom row first): image row r goes to GL row r, so the
    // rows come back top first; frag is where the pixel sits in the unflipped frame.
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec2 frag = vec2(gl_FragCoord.x, float(size.y) - gl_FragCoord.y);
#else
    ivec2 p = ivec2(int(gl_FragCoord.x), size.y - 1 - int(gl_FragCoord.y));  // image row
    vec2 frag = gl_FragCoord.xy;
#endif
    vec3 nn = texelFetch(u_gb_normal, p, 0).xyz;
    float cov = clamp(texelFetch(u_gb_coverage, p, 0).r, 0.0, 1.0);
    if (cov <= 0.0 || dot(nn, nn) < 1e-12) {
        o_color = emit(u_background);
        o_aov_a = o_aov_b = o_aov_c = vec4(0.0);
        return;
    }
#if defined(GB_DEPTH)
    vec2 ndc = frag / vec2(size) * 2.0 - 1.0;
    vec3 P = u_eye + texelFetch(u_gb_depth, p, 0).r * (u_forward + ndc.x * u_ray_x + ndc.y * u_ray_y);
#elif defined(GB_POSITION)
    vec3 P = texelFetch(u_gb_position, p, 0).xyz;
#else
    vec3 P = u_eye + u_forward;  // no point needed by this look (checked on the CPU)
#endif
    vec3 n = normalize(nn);  // filtered silhouettes: shorter than 1
    float x, D;
    vec3 n_shade;
#ifdef GB_SHADOW
    xt_gb_key_visibility = clamp(texelFetch(u_gb_shadow, p, 0).r, 0.0, 1.0);
#endif
    xtoon_eval(P, n, n, x, D, n_shade);
#ifdef GB_UV
    vec4 tone = tone_at(x, D, P, n, texelFetch(u_gb_uv, p, 0).xy);
#else
    vec4 tone = tone_at(x, D, P, n, vec2(0.0));
#endif
    vec3 rgb = tone.rgb;
    float a = tone.a;
#ifdef USE_BLEND
    vec4 m = texelFetch(u_gb_diffuse, p, 0);
    rgb *= m.rgb;
    a *= m.a;
#endif
#ifdef USE_ALPHA
    float alpha = a * cov;
#else
    float alpha = cov;
#endif
    o_color = emit(vec4(rgb * alpha, alpha) + u_background * (1.0 - alpha));
    o_aov_a = vec4(x, D, a, cov);
    o_aov_b = vec4(mat3(u_view) * n_shade, view_depth(P));
#ifdef GB_UV
    o_aov_c = vec4(texelFetch(u_gb_uv, p, 0).xy, 0.0, 1.0);
#else
    o_aov_c = vec4(0.0, 0.0, 0.0, 1.0);
#endif
}
