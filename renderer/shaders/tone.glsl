// Tone texture lookup: texture(tone, vec2(x, 1 - D)) at texel centres.
// The image is uploaded row 0 first, so t = 0 is row 0 = full detail (D = 1).
#pragma once
#include "common.glsl"

#ifdef ANIMATED
uniform sampler2DArray u_tone;
uniform vec3 u_tone_frames;  // (layer floor(t) mod F, layer floor(t)+1 mod F, fract(t))
#else
uniform sampler2D u_tone;
#endif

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
