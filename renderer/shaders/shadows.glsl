// Cast shadows: the visibility v in [0, 1] (1 lit, 0 blocked) of a light at a surface point.
// The tone sources multiply each light's term of x by it (xtoon_tone); D is unchanged, so a
// shadow takes the receiver's own unlit band of its own tone texture.
//
// Two providers of light_visibility(light, P, n) (n: the geometric normal):
// - XT_SHADOWS = K (1..4): shadow maps written by the plan's shadow passes. Slot k is the
//   light XT_SHADOW_LIGHT<k> (its index among the lights, 0 = the key light) with
//   XT_SHADOW_VIEWS<k> views (1: a directional light's orthographic map; 6: a point light's
//   cube faces, tiled 3 x 2 in its map) from XT_SHADOW_FIRST<k> in u_shadow_matrices.
// - GB_SHADOW: the deferred pass reads the key light's visibility from a G-buffer pass
//   (another renderer's shadow), set per pixel in xt_gb_key_visibility.
#pragma once

#if defined(GB_SHADOW)
float xt_gb_key_visibility = 1.0;

float light_visibility(int light, vec3 P, vec3 n) {
    return light == 0 ? xt_gb_key_visibility : 1.0;
}
#define XT_VISIBILITY

#elif defined(XT_SHADOWS)
uniform mat4 u_shadow_matrices[XT_SHADOW_VIEW_COUNT];
uniform vec4 u_shadow_params[XT_SHADOWS];  // texel size, normal offset (texels), depth bias, filter step
uniform vec4 u_shadow_lights[XT_SHADOWS];  // the light: direction toward it (w = 0) or position (w = 1)
uniform sampler2DShadow u_shadow_map0;
#if XT_SHADOWS > 1
uniform sampler2DShadow u_shadow_map1;
#endif
#if XT_SHADOWS > 2
uniform sampler2DShadow u_shadow_map2;
#endif
#if XT_SHADOWS > 3
uniform sampler2DShadow u_shadow_map3;
#endif

// The point's position in slot k's map: (u, v) in the map, window depth. A point light's map
// tiles its six faces 3 x 2; its face is chosen for the shaded point and kept for the points
// near it (the receiver's tangent plane below).
vec3 shadow_coord(int first, int face, int views, vec3 P) {
    vec4 c = u_shadow_matrices[first + face] * vec4(P, 1.0);
    vec3 q = c.xyz / c.w * 0.5 + 0.5;
    if (views == 6) q.xy = (vec2(float(face % 3), float(face / 3)) + q.xy) / vec2(3.0, 2.0);
    return q;
}

// The visibility of slot k's light. Percentage-closer filtering: a 2 x 2 grid of bilinear
// depth comparisons `step` texels apart (at one point when step is 0; each bilinear one reads
// 2 x 2 texels, so step 1 filters 3 x 3 texels). Each comparison is made
// against the receiver's own tangent plane extended to where it reads (a receiver-plane
// depth bias, from the normal: no acne at any angle, and no shift of the shadow), less a
// slope-scaled bias of one texel (the bilinear footprint compares texels up to one texel
// away with one reference) and a constant one (depth quantisation); the point is moved a
// little along its normal first (renderer/rules.py SHADOW_OFFSET_TEXELS: faceted surfaces).
// Explicit level 0: no derivatives are needed, so it runs in any control flow and stage.
float shadow_slot(sampler2DShadow map, int k, int first, int views, vec3 P, vec3 n) {
    vec4 light = u_shadow_lights[k];
    vec4 prm = u_shadow_params[k];
    vec3 l = normalize(light.xyz - light.w * P);
    float texel = prm.x;
    int face = 0;
    if (views == 6) {
        vec3 d = P - light.xyz;
        vec3 a = abs(d);
        if (a.x >= a.y && a.x >= a.z) face = d.x > 0.0 ? 0 : 1;
        else if (a.y >= a.z) face = d.y > 0.0 ? 2 : 3;
        else face = d.z > 0.0 ? 4 : 5;
        texel *= max(a.x, max(a.y, a.z));
    }
    float nl = clamp(dot(n, l), -1.0, 1.0);
    float sin_t = sqrt(max(1.0 - nl * nl, 0.0));
    vec3 Po = P + n * (prm.y * texel * sin_t);
    vec4 c = u_shadow_matrices[first + face] * vec4(Po, 1.0);
    if (c.w <= 0.0) return 1.0;
    vec3 q = shadow_coord(first, face, views, Po);
    if (any(lessThan(q.xy, vec2(0.0))) || any(greaterThan(q.xy, vec2(1.0)))) {
        return 1.0;  // outside the map: no caster lies between the point and the light
    }

    // The tangent plane's depth per (u, v), from two steps of a texel along it.
    vec3 t1 = normalize(cross(n, abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0)));
    vec3 q1 = shadow_coord(first, face, views, Po + t1 * texel) - q;
    vec3 q2 = shadow_coord(first, face, views, Po + cross(n, t1) * texel) - q;
    mat2 J = mat2(q1.xy, q2.xy);
    vec2 grad = abs(determinant(J)) > 1e-20 ? vec2(q1.z, q2.z) * inverse(J) : vec2(0.0);
    // Nearly edge-on to the light (x is ~0 there): the plane's slope held to tan(83 deg).
    grad *= min(1.0, 8.0 * abs(nl) / max(sin_t, 1e-6));
    // The views are fitted to the casters: a receiver beyond the far plane lies behind all
    // of them (it compares as the farthest depth), one before the near plane in front.
    if (q.z >= 1.0) {
        q.z = 1.0;
        grad = vec2(0.0);
    }
    vec2 texel_uv = 1.0 / vec2(textureSize(map, 0));
    float ref = q.z - prm.z - dot(abs(grad), texel_uv);
    // Step 0 puts the four comparisons at one place: no branch to one comparison, since a
    // CPU rasteriser (llvmpipe) runs both sides of a branch for its SIMD lanes.
    vec2 h = 0.5 * prm.w * texel_uv;
    vec2 d0 = vec2(-h.x, -h.y), d1 = vec2(h.x, -h.y), d2 = vec2(-h.x, h.y), d3 = h;
    return 0.25 * (textureLod(map, vec3(q.xy + d0, ref + dot(grad, d0)), 0.0)
                   + textureLod(map, vec3(q.xy + d1, ref + dot(grad, d1)), 0.0)
                   + textureLod(map, vec3(q.xy + d2, ref + dot(grad, d2)), 0.0)
                   + textureLod(map, vec3(q.xy + d3, ref + dot(grad, d3)), 0.0));
}

float light_visibility(int light, vec3 P, vec3 n) {
    if (light == XT_SHADOW_LIGHT0) {
        return shadow_slot(u_shadow_map0, 0, XT_SHADOW_FIRST0, XT_SHADOW_VIEWS0, P, n);
    }
#if XT_SHADOWS > 1
    if (light == XT_SHADOW_LIGHT1) {
        return shadow_slot(u_shadow_map1, 1, XT_SHADOW_FIRST1, XT_SHADOW_VIEWS1, P, n);
    }
#endif
#if XT_SHADOWS > 2
    if (light == XT_SHADOW_LIGHT2) {
        return shadow_slot(u_shadow_map2, 2, XT_SHADOW_FIRST2, XT_SHADOW_VIEWS2, P, n);
    }
#endif
#if XT_SHADOWS > 3
    if (light == XT_SHADOW_LIGHT3) {
        return shadow_slot(u_shadow_map3, 3, XT_SHADOW_FIRST3, XT_SHADOW_VIEWS3, P, n);
    }
#endif
    return 1.0;
}
#define XT_VISIBILITY

#ifdef X_SOURCE_LIGHT_DIRECTION_NORMAL
uniform float u_shadow_intensity[XT_SHADOWS];

// Eq. 2's summed light vector with each shadow-casting light's term scaled by its visibility:
// sum_i w_i v_i t_i = (S - n P) - sum_k w_k (1 - v_k) t_k, t = L - P (point) or d (directional;
// with a directional light present the point lights are not in the sum: u_ld_count = 0).
vec3 slot_term(int k, vec3 P) {
    vec4 light = u_shadow_lights[k];
    if (light.w > 0.0 && u_ld_count == 0.0) return vec3(0.0);
    return u_shadow_intensity[k] * (light.xyz - light.w * P);
}

vec3 shadowed_light_sum(vec3 P, vec3 n) {
    vec3 s = u_ld_sum - u_ld_count * P;
    s -= (1.0 - light_visibility(XT_SHADOW_LIGHT0, P, n)) * slot_term(0, P);
#if XT_SHADOWS > 1
    s -= (1.0 - light_visibility(XT_SHADOW_LIGHT1, P, n)) * slot_term(1, P);
#endif
#if XT_SHADOWS > 2
    s -= (1.0 - light_visibility(XT_SHADOW_LIGHT2, P, n)) * slot_term(2, P);
#endif
#if XT_SHADOWS > 3
    s -= (1.0 - light_visibility(XT_SHADOW_LIGHT3, P, n)) * slot_term(3, P);
#endif
    return s;
}
#endif
#endif
