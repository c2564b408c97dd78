// Tone texture lookup: texture(tone, vec2(x, 1 - D)) at texel centres.
// The image is uploaded row 0 first, so t = 0 is row 0 = full detail (D = 1).
#pragma once
#include "common.glsl"

#if defined(PATTERN_UV) || defined(PATTERN_OBJECT) || defined(PATTERN_SCREEN)
#define XT_PATTERN
// A tonal art map (renderer/tam.py): layer v * L + k is tone level k (lightest first) of
// detail row v (row 0 = full detail); its mip levels are drawn, not filtered.
uniform sampler2DArray u_tone;
uniform vec2 u_tam_shape;      // (L levels, V rows)
uniform vec2 u_pattern_scale;  // pattern tiles per unit (uv or object unit, or pixel), per axis
#elif defined(ANIMATED)
uniform sampler2DArray u_tone;
uniform vec3 u_tone_frames;  // (layer floor(t) mod F, layer floor(t)+1 mod F, fract(t))
#else
uniform sampler2D u_tone;
#endif

#ifndef XT_PATTERN
// x = 0 hits column 0's centre exactly, x = 1 the last column's centre; same for rows.
vec2 tone_coords(float x, float D, vec2 size) {
    return (0.5 + vec2(x, 1.0 - D) * (size - 1.0)) / size;
}

// Straight-alpha linear RGBA (the texture holds premultiplied linear colour).
vec4 sample_tone(float x, float D) {
#ifdef ANIMATED
    vec2 uv = tone_coords(x, D, vec2(textureSize(u_tone, 0).xy));
    vec4 c = mix(texture(u_tone, vec3(uv, u_tone_frames.x)),
                 texture(u_tone, vec3(uv, u_tone_frames.y)), u_tone_frames.z);
#else
    vec4 c = texture(u_tone, tone_coords(x, D, vec2(textureSize(u_tone, 0))));
#endif
    return unpremultiply(c);
}
#endif

#ifdef XT_PATTERN
// The art map at pattern coordinate c: x picks and blends the two nearest tone levels,
// D the two nearest detail rows, as X-Toon's (x, D) lookup does between texels.
// Premultiplied linear (blended as such); the caller unpremultiplies.
vec4 pattern_tap(vec2 c, float x, float D) {
    float t = (1.0 - clamp(x, 0.0, 1.0)) * (u_tam_shape.x - 1.0);
    float r = (1.0 - clamp(D, 0.0, 1.0)) * (u_tam_shape.y - 1.0);
    float k0 = floor(t), v0 = floor(r);
    float k1 = min(k0 + 1.0, u_tam_shape.x - 1.0), v1 = min(v0 + 1.0, u_tam_shape.y - 1.0);
    vec2 g = vec2(dFdx(c)), h = vec2(dFdy(c));  // one footprint for every tap (mip choice)
    vec4 a = mix(textureGrad(u_tone, vec3(c, v0 * u_tam_shape.x + k0), g, h),
                 textureGrad(u_tone, vec3(c, v0 * u_tam_shape.x + k1), g, h), t - k0);
    if (u_tam_shape.y > 1.0) {
        vec4 b = mix(textureGrad(u_tone, vec3(c, v1 * u_tam_shape.x + k0), g, h),
                     textureGrad(u_tone, vec3(c, v1 * u_tam_shape.x + k1), g, h), t - k0);
        a = mix(a, b, r - v0);
    }
    return a;
}

// Straight-alpha linear RGBA of the art map for a surface point: its pattern coordinate
// from the mesh's uv (PATTERN_UV), triplanar object-space position (PATTERN_OBJECT: no UVs
// needed, marks stick to the surface), or the pixel (PATTERN_SCREEN: marks of fixed size).
vec4 sample_pattern(float x, float D, vec3 P, vec3 n, vec2 uv) {
#if defined(PATTERN_UV)
    vec4 c = pattern_tap(uv * u_pattern_scale, x, D);
#elif defined(PATTERN_OBJECT)
    vec3 w = pow(abs(n), vec3(4.0));
    w /= max(w.x + w.y + w.z, 1e-6);
    vec4 c = w.x * pattern_tap(P.zy * u_pattern_scale, x, D)
           + w.y * pattern_tap(P.xz * u_pattern_scale, x, D)
           + w.z * pattern_tap(P.xy * u_pattern_scale, x, D);
#else
    vec4 c = pattern_tap(gl_FragCoord.xy * u_pattern_scale, x, D);
#endif
    return unpremultiply(c);
}
#endif

// The tone colour of a surface point, whatever the space: X-Toon's (x, D) lookup, or the
// art map at the point's pattern coordinate (uv is read by PATTERN_UV only).
vec4 tone_at(float x, float D, vec3 P, vec3 n, vec2 uv) {
#ifdef XT_PATTERN
    return sample_pattern(x, D, P, n, uv);
#else
    return sample_tone(x, D);
#endif
}
