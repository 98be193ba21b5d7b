#version 450
// Benchmark cost pass: floor.fetch's two fetches, with the cube's coordinate made of every
// input the reflect program reads (tc1, tc2 and tc3 whole, where floor.fetch reads tc1.xyz),
// by nine additions and nothing else. Its time over floor.fetch is what interpolating the
// reflect program's nine more components costs: the part of its ratio that no formulation of
// the stages can remove.
#include "bindings.glsl"
#include "stage_inputs.glsl"

layout(binding = BINDING_STAGE0_TEXTURE) uniform sampler2D normal_map;
layout(binding = BINDING_ENV_CUBE) uniform samplerCube env_cube;

void main() {
    vec4 texel = texture(normal_map, tc0.xy);
    vec3 e = vec3(tc1.w, tc2.w, tc3.w);
    vec4 env = texture(env_cube, tc1.xyz + tc2.xyz + tc3.xyz + e);
    out_color = vec4(env.rgb, texel.a);
}
