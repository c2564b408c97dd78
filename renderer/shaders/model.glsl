// Model colour for texture blending: base-colour texture x vertex colour x material colour.
#pragma once
#include "common.glsl"

uniform sampler2D u_base_texture;  // premultiplied linear; uploaded so that v = 0 is the image bottom
uniform vec4 u_base_color;         // linear rgb, alpha

vec4 model_color(vec2 uv, vec4 vertex_color_linear) {
#ifdef XT_GLTF_INPUTS
    uv.y = 1.0 - uv.y;  // exports: the image uploaded row 0 first, as glTF and engines do
#endif
    return unpremultiply(texture(u_base_texture, uv)) * vertex_color_linear * u_base_color;
}
