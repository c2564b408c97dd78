// Lights. A light is a vec4: xyz = direction toward the light (w = 0) or position (w = 1),
// so the unit vector from P toward it is normalize(xyz - w * P) with no branch.
#pragma once

#if defined(X_SOURCE_LAMBERT) || defined(X_SOURCE_HALF_LAMBERT) || defined(X_SOURCE_LIGHT_DIRECTION_KEY) || defined(D_SOURCE_HIGHLIGHT)
#define XT_KEY_LIGHT
uniform vec4 u_key_light;

vec3 key_light_dir(vec3 P) {
    return normalize(u_key_light.xyz - u_key_light.w * P);
}
#endif

#ifdef X_SOURCE_LAMBERT_SUM
uniform int u_light_count;
uniform vec4 u_lights[MAX_LIGHTS];
uniform float u_light_weights[MAX_LIGHTS];
#endif

#if defined(X_SOURCE_LIGHT_DIRECTION_KEY) || defined(X_SOURCE_LIGHT_DIRECTION_NORMAL) || defined(D_SOURCE_LIGHT_DIRECTION)
#define XT_LIGHT_DIRECTION
// X^2-Toon Eq. 2: Dir = normalize(sum_i (L_i - P)) = normalize(S - n P) with S = sum_i L_i,
// so two uniforms replace the per-light loop: the cost does not depend on the light count.
// (Intensity-weighted: S = sum w_i L_i, n = sum w_i; directional lights, see renderer docs.)
uniform vec3 u_ld_sum;
uniform float u_ld_count;

vec3 light_direction(vec3 P) {
    vec3 d = u_ld_sum - u_ld_count * P;
    float len = length(d);
    return len > 1e-30 ? d / len : vec3(0.0);
}
#endif
