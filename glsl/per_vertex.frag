#version 450
// Per-vertex reflection mapping, the paper's baseline: r = u - 2n(n.u) was computed per vertex
// and taken to cube-map space (GL's REFLECTION_MAP texgen and the texture matrix); here it is
// only interpolated and looked up:
//   stage 0 TEXTURE_CUBE_MAP   cube fetch at (s0, t0, r0); q ignored
#include "bindings.glsl"
#include "stage_inputs.glsl"

layout(binding = BINDING_ENV_CUBE) uniform samplerCube env_cube;

void main() {
    PROBE(probe_operand, vec4(0.0));
    PROBE(probe_dots, vec4(0.0));
    PROBE(probe_eye, vec4(0.0));
    PROBE(probe_lookup, vec4(tc0.xyz, probe_dependent_lod(env_cube, tc0.xyz)));
    out_color = texture(env_cube, tc0.xyz);
}
