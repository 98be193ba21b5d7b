// The four interpolated texture-coordinate sets, (s, t, r, q) of stages 0..3, as every
// fragment program receives them from glsl/texture_shader.vert, and the program's outputs.
#ifndef STAGE_INPUTS_GLSL
#define STAGE_INPUTS_GLSL

#include "bindings.glsl"

layout(location = 0) in vec4 tc0;
layout(location = 1) in vec4 tc1;
layout(location = 2) in vec4 tc2;
layout(location = 3) in vec4 tc3;

layout(location = 0) out vec4 out_color;

layout(constant_id = SPEC_STAGE0_PROJECTIVE) const bool stage0_projective = false;
// lod = "gradients". Stage 0's own lookup keeps texture(): its coordinates are interpolated
// inputs, so its implicit derivatives already are the inputs' (textureGrad with dFdx(st) is
// the same lookup). Only the dependent lookups change.
layout(constant_id = SPEC_LOD_GRADIENTS) const bool lod_gradients = false;

// TEXTURE_2D's coordinates (s/q, t/q) (NV_texture_shader 3.8.13.1.3, table 3.C).
vec2 stage0_coords() {
    return stage0_projective ? tc0.xy / tc0.w : tc0.xy;
}

#ifdef PROBES
// Probe mode (build.rs compiles every fragment program a second time with PROBES): the
// stages' intermediate values go to RGBA32F attachments, so a failure can name its stage.
layout(location = 1) out vec4 probe_operand;  // the decoded stage-0 texel
layout(location = 2) out vec4 probe_dots;     // the DOT_PRODUCT results
layout(location = 3) out vec4 probe_eye;      // e = (q1, q2, q3)
layout(location = 4) out vec4 probe_lookup;   // R, or the dependent (s', t')
#define PROBE(out_var, value) out_var = value
// The w of the operand and lookup probes: the λ an implicit-LOD lookup at these coordinates
// computes (textureQueryLod's y, "the computed level of detail relative to the base level",
// SPIR-V OpImageQueryLod), which the model holds against the interval the spec allows. With
// lod = "gradients" the dependent lookup's λ is not the implicit one: 0, and not checked.
#define probe_lod(map, c) textureQueryLod(map, c).y
#define probe_dependent_lod(map, c) (lod_gradients ? 0.0 : textureQueryLod(map, c).y)
#else
#define PROBE(out_var, value)
#endif

#endif
