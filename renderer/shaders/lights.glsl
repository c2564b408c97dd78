// Lights. A light is a vec4: xyz = direction toward the light (w = 0) or position (w = 1),
// so the unit vector from P toward it is normalize(xyz - w * P) with no branch.
#pragma once

// Which lights a program needs is decided by the source tables (renderer/sources.py): a
// source whose uniforms include u_key_light gets XT_KEY_LIGHT, one that reads Eq. 2's
// light direction gets XT_LIGHT_DIRECTION, lambert_sum gets XT_LIGHT_LIST (look_defines).
#ifdef XT_KEY_LIGHT
uniform vec4 u_key_light;

vec3 key_light_dir(vec3 P) {
    return normalize(u_key_light.xyz - u_key_light.w * P);
}
#endif

#ifdef XT_LIGHT_LIST
uniform int u_light_count;
uniform vec4 u_lights[MAX_LIGHTS];
uniform float u_light_weights[MAX_LIGHTS];
#endif

#ifdef XT_LIGHT_DIRECTION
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
