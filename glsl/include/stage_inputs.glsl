// The four interpolated texture-coordinate sets, (s, t, r, q) of stages 0..3, as every
// fragment program receives them from glsl/texture_shader.vert.
#ifndef STAGE_INPUTS_GLSL
#define STAGE_INPUTS_GLSL

layout(location = 0) in vec4 tc0;
layout(location = 1) in vec4 tc1;
layout(location = 2) in vec4 tc2;
layout(location = 3) in vec4 tc3;

layout(location = 0) out vec4 out_color;

#endif
