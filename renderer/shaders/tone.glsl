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
#elif defined(XT_TONE_STRAIGHT)
// Exports (tonekit.export): the tone image as engines load a PNG, straight alpha, decoded
// from sRGB by the sampler, row 0 = full detail; an animation's F frames stacked top to
// bottom in the one image.
uniform sampler2D u_tone;
#ifdef ANIMATED
uniform vec3 u_tone_frames;
uniform float u_tone_frame_count;
#endif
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

#ifdef XT_TONE_STRAIGHT
vec4 tone_texel(int x, int y) {
    vec4 c = texelFetch(u_tone, ivec2(x, y), 0);
    return vec4(c.rgb * c.a, c.a);
}

// Bilinear between texel centres, on premultiplied colour and by hand: what tonekit's
// premultiplied texture gives with the sampler's filtering (a straight-alpha texture
// filtered by the sampler would bleed the colour of transparent texels).
vec4 tone_bilinear(float x, float D, int row0, ivec2 size) {
    vec2 f = clamp(vec2(x, 1.0 - D), 0.0, 1.0) * vec2(size - 1);
    ivec2 p = ivec2(floor(f));
    ivec2 q = min(p + 1, size - 1);
    vec2 t = f - vec2(p);
    vec4 a = mix(tone_texel(p.x, row0 + p.y), tone_texel(q.x, row0 + p.y), t.x);
    vec4 b = mix(tone_texel(p.x, row0 + q.y), tone_texel(q.x, row0 + q.y), t.x);
    return mix(a, b, t.y);
}
#endif

// Straight-alpha linear RGBA (the texture holds premultiplied linear colour).
vec4 sample_tone(float x, float D) {
#if defined(XT_TONE_STRAIGHT) && defined(ANIMATED)
    ivec2 size = textureSize(u_tone, 0);
    size.y /= int(u_tone_frame_count);
    vec4 c = mix(tone_bilinear(x, D, int(u_tone_frames.x) * size.y, size),
                 tone_bilinear(x, D, int(u_tone_frames.y) * size.y, size), u_tone_frames.z);
#elif defined(XT_TONE_STRAIGHT)
    vec4 c = tone_bilinear(x, D, 0, textureSize(u_tone, 0));
#elif defined(ANIMATED)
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
// The art map at pattern coordinate c, with c's screen derivatives g, h (one footprint for
// every tap: the mip choice): x picks and blends the two nearest tone levels, D the two
// nearest detail rows, as X-Toon's (x, D) lookup does between texels. Premultiplied
// linear (blended as such); the caller unpremultiplies. Explicit derivatives, so that a
// caller may branch around it.
vec4 pattern_tap(vec2 c, vec2 g, vec2 h, float x, float D) {
    float t = (1.0 - clamp(x, 0.0, 1.0)) * (u_tam_shape.x - 1.0);
    float r = (1.0 - clamp(D, 0.0, 1.0)) * (u_tam_shape.y - 1.0);
    float k0 = floor(t), v0 = floor(r);
    float k1 = min(k0 + 1.0, u_tam_shape.x - 1.0), v1 = min(v0 + 1.0, u_tam_shape.y - 1.0);
    vec4 a = mix(textureGrad(u_tone, vec3(c, v0 * u_tam_shape.x + k0), g, h),
                 textureGrad(u_tone, vec3(c, v0 * u_tam_shape.x + k1), g, h), t - k0);
    if (u_tam_shape.y > 1.0) {
        vec4 b = mix(textureGrad(u_tone, vec3(c, v1 * u_tam_shape.x + k0), g, h),
                     textureGrad(u_tone, vec3(c, v1 * u_tam_shape.x + k1), g, h), t - k0);
        a = mix(a, b, r - v0);
    }
    return a;
}

vec4 pattern_tap(vec2 c, float x, float D) {
    return pattern_tap(c, dFdx(c), dFdy(c), x, D);
}

#ifdef PATTERN_OBJECT
// Triplanar blending in a narrow transition band. Where two projections blend, each one's
// marks are drawn at part of their ink: two sets of grey dots where one set of ink dots
// should be, so the band is kept narrow (the wide blend of pow(|n|, 4) made most of a
// curved surface such a blend, and stipple read as grey specks). The projection along the
// normal's largest axis has weight 1; the second largest ramps in linearly only while its
// |n| component is within TRIPLANAR_BAND of the largest (equal weights where the largest
// axis changes, so the blend is continuous there: about the band of pow(|n|, 16)); the
// third is left out (it could only enter within the band of a cube-like corner). So a
// pixel takes one projection or two, never three: a branch skips the second where its
// weight is 0 (a GPU skips it for whole blocks; llvmpipe runs both sides of a branch and
// pays two taps, not the three of a three-way blend).
#ifndef TRIPLANAR_BAND
#define TRIPLANAR_BAND 0.1
#endif

// A projection of P (or of its derivatives): axis 0 -> zy, 1 -> xz, 2 -> xy.
vec2 triplanar_project(vec3 v, int axis) {
    return axis == 0 ? v.zy : (axis == 1 ? v.xz : v.xy);
}

int largest_axis(vec3 a) {
    return (a.x >= a.y && a.x >= a.z) ? 0 : (a.y >= a.z ? 1 : 2);
}

vec4 triplanar_pattern(vec3 P, vec3 n, float x, float D) {
    vec3 a = abs(n);
    int i = largest_axis(a);
    vec3 rest = a;
    rest[i] = -1.0;
    int j = largest_axis(rest);
    float wj = clamp(1.0 - (a[i] - a[j]) * (1.0 / TRIPLANAR_BAND), 0.0, 1.0);
    // Derivatives before the branch; a projection's are those of P's two axes.
    vec3 gx = dFdx(P), gy = dFdy(P);
    vec2 sc = u_pattern_scale;
    vec4 c = pattern_tap(triplanar_project(P, i) * sc, triplanar_project(gx, i) * sc,
                         triplanar_project(gy, i) * sc, x, D);
    if (wj > 0.0) {
        vec4 cj = pattern_tap(triplanar_project(P, j) * sc, triplanar_project(gx, j) * sc,
                              triplanar_project(gy, j) * sc, x, D);
        c = (c + wj * cj) / (1.0 + wj);
    }
    return c;
}
#endif

// Straight-alpha linear RGBA of the art map for a surface point: its pattern coordinate
// from the mesh's uv (PATTERN_UV), triplanar object-space position (PATTERN_OBJECT: no UVs
// needed, marks stick to the surface), or the pixel (PATTERN_SCREEN: marks of fixed size).
vec4 sample_pattern(float x, float D, vec3 P, vec3 n, vec2 uv) {
#if defined(PATTERN_UV)
    vec4 c = pattern_tap(uv * u_pattern_scale, x, D);
#elif defined(PATTERN_OBJECT)
    vec4 c = triplanar_pattern(P, n, x, D);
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
