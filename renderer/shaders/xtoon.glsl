// X-Toon attributes at one surface point: detail D, shading normal n' and tone x.
#pragma once
#include "common.glsl"
#include "camera.glsl"
#include "lights.glsl"
#include "shadows.glsl"

// ---- detail D (attribute maps) -----------------------------------------------------------
#if defined(D_SOURCE_CONSTANT)
uniform float u_c;
#elif defined(D_SOURCE_DEPTH)
uniform float u_z_min;   // D = 1 at z_min
uniform float u_log_r;   // log(z_max / z_min)
#elif defined(D_SOURCE_FOCUS)
uniform vec4 u_focus;    // (z_c - z_min, z_c + z_min, log far ratio, log near ratio)
#elif defined(D_SOURCE_ORIENTATION) || defined(D_SOURCE_HIGHLIGHT) || defined(D_SOURCE_LIGHT_DIRECTION)
uniform float u_exponent; // r (orientation, light_direction) or s (highlight)
#endif

float xtoon_detail(vec3 P, vec3 n) {
#if defined(D_SOURCE_CONSTANT)
    return u_c;
#elif defined(D_SOURCE_DEPTH)
    float z = max(view_depth(P), 1e-30);
    return 1.0 - log(z / u_z_min) / u_log_r;
#elif defined(D_SOURCE_FOCUS)
    float z = distance(P, u_eye);  // focus uses the distance to the eye
    if (z > u_focus.y) return 1.0 - log(z / u_focus.y) / u_focus.z;
    if (z < u_focus.x) return 1.0 - log(z / u_focus.x) / u_focus.w;
    return 1.0;
#elif defined(D_SOURCE_ORIENTATION)
    return pow(abs(dot(n, normalize(u_eye - P))), u_exponent);
#elif defined(D_SOURCE_HIGHLIGHT)
    vec3 v = normalize(u_eye - P);
    vec3 l = key_light_dir(P);
#ifdef HIGHLIGHT_BLINN
    return pow(max(dot(n, normalize(l + v)), 0.0), u_exponent);
#else
    return pow(abs(dot(v, reflect(-l, n))), u_exponent);
#endif
#elif defined(D_SOURCE_ANGLE)
    // X^2-Toon Eq. 1 with the camera's look-at vector f, not the per-point view vector.
    return 1.0 - acos(clamp(dot(-u_forward, n), -1.0, 1.0)) / PI;
#elif defined(D_SOURCE_LIGHT_DIRECTION)
    return pow(max(dot(n, light_direction(P)), 0.0), u_exponent);
#else
#error "no D_SOURCE_* defined"
#endif
}

// ---- shape abstraction n' = normalize(mix(n, n_abs, s)) ----------------------------------
#if defined(SHAPE_SPHERE) || defined(SHAPE_ELLIPSOID) || defined(SHAPE_SMOOTH)
#define XT_SHAPE
uniform float u_shape_amount;
#endif
#if defined(SHAPE_SPHERE) || defined(SHAPE_ELLIPSOID)
uniform vec3 u_shape_center;     // centre of the model bounds
#endif
#ifdef SHAPE_ELLIPSOID
uniform vec3 u_shape_inv_axes2;  // 1 / a_i^2 for the bounding-box half extents a_i
#endif

vec3 xtoon_shape_normal(vec3 P, vec3 n, vec3 n_smooth, float s) {
#if defined(SHAPE_SPHERE)
    vec3 n_abs = normalize(P - u_shape_center);
#elif defined(SHAPE_ELLIPSOID)
    vec3 n_abs = normalize((P - u_shape_center) * u_shape_inv_axes2);  // implicit's gradient
#elif defined(SHAPE_SMOOTH)
    vec3 n_abs = normalize(n_smooth);
#else
    vec3 n_abs = n;
#endif
    vec3 m = mix(n, n_abs, s);
    float len = length(m);
    return len > 1e-6 ? m / len : n;
}

// ---- tone x ------------------------------------------------------------------------------
// With cast shadows (XT_VISIBILITY, shadows.glsl) each light's term is multiplied by its
// visibility v: the Look table's x sources say what each does with it (renderer/sources.py).
// n is the shading normal, n_geo the geometric one (the shadow lookup's normal offset).
float xtoon_tone(vec3 P, vec3 n, vec3 n_geo) {
#if defined(X_SOURCE_LAMBERT)
#ifdef XT_VISIBILITY
    float t = max(dot(n, key_light_dir(P)), 0.0);
    return t > 0.0 ? t * light_visibility(0, P, n_geo) : 0.0;  // no lookup where t is 0
#else
    return max(dot(n, key_light_dir(P)), 0.0);
#endif
#elif defined(X_SOURCE_LAMBERT_SUM)
    float x = 0.0;  // one ramp lookup for the summed light
    for (int i = 0; i < u_light_count; ++i) {
        vec3 l = normalize(u_lights[i].xyz - u_lights[i].w * P);
#ifdef XT_VISIBILITY
        float t = u_light_weights[i] * max(dot(n, l), 0.0);
        x += t > 0.0 ? t * light_visibility(i, P, n_geo) : 0.0;
#else
        x += u_light_weights[i] * max(dot(n, l), 0.0);
#endif
    }
    return x;
#elif defined(X_SOURCE_HALF_LAMBERT)
#ifdef XT_VISIBILITY
    // The light's term max(n.l, 0) is blocked; the wrap below the terminator is not.
    float nl = dot(n, key_light_dir(P));
    float v = nl > 0.0 ? light_visibility(0, P, n_geo) : 1.0;
    return 0.5 * (max(nl, 0.0) * v + min(nl, 0.0)) + 0.5;
#else
    return 0.5 * dot(n, key_light_dir(P)) + 0.5;
#endif
#elif defined(X_SOURCE_LIGHT_DIRECTION_KEY)
#ifdef XT_VISIBILITY
    float t = max(dot(light_direction(P), key_light_dir(P)), 0.0);
    return t > 0.0 ? t * light_visibility(0, P, n_geo) : 0.0;
#else
    return max(dot(light_direction(P), key_light_dir(P)), 0.0);  // Eq. 2, literal reading
#endif
#elif defined(X_SOURCE_LIGHT_DIRECTION_NORMAL)
#if defined(XT_VISIBILITY) && defined(XT_SHADOWS)
    // Eq. 2 with each shadowed light's term scaled by its visibility, over the unshadowed
    // sum's length: x = max(n . l, 0) v for one light, Eq. 2 where nothing is blocked.
    float len = length(u_ld_sum - u_ld_count * P);
    return len > 1e-30 ? max(dot(n, shadowed_light_sum(P, n_geo) / len), 0.0) : 0.0;
#elif defined(XT_VISIBILITY)
    float t = max(dot(n, light_direction(P)), 0.0);
    return t > 0.0 ? t * light_visibility(0, P, n_geo) : 0.0;
#else
    return max(dot(n, light_direction(P)), 0.0);
#endif
#else
#error "no X_SOURCE_* defined"
#endif
}

// D from the geometric normal; x from the shading normal (shape abstraction changes tone only).
void xtoon_eval(vec3 P, vec3 n_geo, vec3 n_smooth, out float x, out float D, out vec3 n_shade) {
    vec3 n = normalize(n_geo);
    D = clamp(xtoon_detail(P, n), 0.0, 1.0);
#ifdef XT_SHAPE
#ifdef SHAPE_FROM_DETAIL
    float s = u_shape_amount * (1.0 - D);
#else
    float s = u_shape_amount;
#endif
    n_shade = xtoon_shape_normal(P, n, n_smooth, s);
#else
    n_shade = n;
#endif
    x = clamp(xtoon_tone(P, n_shade, n), 0.0, 1.0);
}
