// Shared helpers: constants and the sRGB transfer curve (IEC 61966-2-1, as generators/color.py).
#pragma once

const float PI = 3.14159265358979323846;

vec3 srgb_to_linear(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(pow((c + 0.055) / 1.055, vec3(2.4)), c / 12.92, lessThanEqual(c, vec3(0.04045)));
}

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, c * 12.92, lessThanEqual(c, vec3(0.0031308)));
}

// Textures are stored premultiplied (so linear filtering does not bleed the colour of
// transparent texels); shading works on straight colour.
vec4 unpremultiply(vec4 c) {
    return vec4(c.a > 0.0 ? c.rgb / c.a : vec3(0.0), c.a);
}
