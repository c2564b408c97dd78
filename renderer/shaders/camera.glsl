// Camera uniforms shared by the vertex and fragment stages.
#pragma once

uniform vec3 u_eye;      // world-space eye position
uniform vec3 u_forward;  // unit look-at vector f, constant for the frame

// Distance along the view axis (-z_eye): the "depth" of the X-Toon formulas.
float view_depth(vec3 P) {
    return dot(P - u_eye, u_forward);
}
