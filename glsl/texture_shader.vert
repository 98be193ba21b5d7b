#version 450
// Per-vertex set-up is done once on the CPU (src/scene/), the way the paper's demos used
// NV_vertex_program: the vertex stage only passes the four texture-coordinate sets through, so
// the GPU and the CPU model start from bit-identical vertex data.
#include "bindings.glsl"

layout(location = LOCATION_POSITION) in vec4 in_position;
layout(location = LOCATION_TEXCOORD0 + 0) in vec4 in_tc0;
layout(location = LOCATION_TEXCOORD0 + 1) in vec4 in_tc1;
layout(location = LOCATION_TEXCOORD0 + 2) in vec4 in_tc2;
layout(location = LOCATION_TEXCOORD0 + 3) in vec4 in_tc3;

layout(location = 0) out vec4 tc0;
layout(location = 1) out vec4 tc1;
layout(location = 2) out vec4 tc2;
layout(location = 3) out vec4 tc3;

void main() {
    gl_Position = in_position;
    tc0 = in_tc0;
    tc1 = in_tc1;
    tc2 = in_tc2;
    tc3 = in_tc3;
}
