#version 450
// Benchmark floor: the two texture fetches of the true reflective program (the normal map and
// the cube) with no math between them, so a variant's time over this floor is its arithmetic.
#include "bindings.glsl"
#include "stage_inputs.glsl"

layout(binding = BINDING_STAGE0_TEXTURE) uniform sampler2D normal_map;
layout(binding = BINDING_ENV_CUBE) uniform samplerCube env_cube;

void main() {
    vec4 texel = texture(normal_map, tc0.xy);
    vec4 env = texture(env_cube, tc1.xyz);
    // The texel's alpha (1 in every normal format) keeps its fetch alive without arithmetic.
    out_color = vec4(env.rgb, texel.a);
}
