#version 330 core
// Final pass: (OIT resolve) -> (outline) -> straight alpha -> sRGB.
#include "common.glsl"

uniform sampler2D u_color;        // premultiplied linear colour, or the OIT accumulation
#ifdef COMPOSITE_OIT
uniform sampler2D u_oit_weight;   // r: sum of w a
#ifdef COMPOSITE_OIT_UNDER
uniform sampler2D u_under;        // what the layers lie over: the other passes' colour
#else
uniform vec4 u_background;        // premultiplied linear
#endif
#endif
#ifdef USE_OUTLINE
uniform sampler2D u_aov_a;        // .a = coverage
uniform sampler2D u_aov_b;        // .xyz = normal, .w = depth
uniform int u_outline_radius;
uniform float u_outline_r2;
uniform vec3 u_outline_color;     // linear
uniform float u_depth_threshold;  // relative depth jump
uniform float u_normal_cos;       // cos of the crease angle
#ifdef OUTLINE_OBJECTS
uniform sampler2D u_aov_d;        // .r = object index (a scene: edges between objects too)
#endif

// A covered pixel is on a line when a neighbour within the width is background
// (silhouette), lies farther by more than the threshold (depth edge; the line goes on the
// nearer side), or has a normal turned by more than the crease angle.
float outline_edge(ivec2 p) {
    if (texelFetch(u_aov_a, p, 0).a < 0.5) return 0.0;
    vec4 b = texelFetch(u_aov_b, p, 0);
    ivec2 size = textureSize(u_aov_a, 0);
    for (int dy = -u_outline_radius; dy <= u_outline_radius; ++dy) {
        for (int dx = -u_outline_radius; dx <= u_outline_radius; ++dx) {
            if ((dx == 0 && dy == 0) || float(dx * dx + dy * dy) > u_outline_r2) continue;
            ivec2 q = p + ivec2(dx, dy);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
            if (texelFetch(u_aov_a, q, 0).a < 0.5) return 1.0;
            vec4 bq = texelFetch(u_aov_b, q, 0);
            if (bq.w - b.w > u_depth_threshold * b.w) return 1.0;
            if (dot(b.xyz, bq.xyz) < u_normal_cos) return 1.0;
#ifdef OUTLINE_OBJECTS
            // another object: the line goes on the nearer side (both sides at equal depth)
            if (texelFetch(u_aov_d, q, 0).r != texelFetch(u_aov_d, p, 0).r && bq.w >= b.w) return 1.0;
#endif
        }
    }
    return 0.0;
}
#endif

layout(location = 0) out vec4 o_color;  // sRGB, straight alpha

void main() {
#ifdef READBACK_TOP_FIRST
    // Read back by glReadPixels (bottom row first): write the image upside down, so the
    // rows come back top first with no flipping copy. The inputs are fetched unflipped.
    ivec2 p = ivec2(int(gl_FragCoord.x), textureSize(u_color, 0).y - 1 - int(gl_FragCoord.y));
#else
    ivec2 p = ivec2(gl_FragCoord.xy);
#endif
    vec4 c = texelFetch(u_color, p, 0);
#ifdef COMPOSITE_OIT
    float reveal = c.a;
    float wsum = texelFetch(u_oit_weight, p, 0).r;
    vec3 avg = wsum > 0.0 ? c.rgb / wsum : vec3(0.0);
#ifdef COMPOSITE_OIT_UNDER
    c = vec4(avg * (1.0 - reveal), 1.0 - reveal) + texelFetch(u_under, p, 0) * reveal;
#else
    c = vec4(avg * (1.0 - reveal), 1.0 - reveal) + u_background * reveal;
#endif
#endif
#ifdef USE_OUTLINE
    c = mix(c, vec4(u_outline_color, 1.0), outline_edge(p));
#endif
    float a = clamp(c.a, 0.0, 1.0);
    vec3 rgb = a > 0.0 ? c.rgb / a : vec3(0.0);
    o_color = vec4(linear_to_srgb(rgb), a);
}
