#version 450
// Offset ("EMBM") bump mapping, the paper's pseudo-reflective technique:
//   stage 0 TEXTURE_2D                       DSDT map: (ds, dt) signed
//   stage 1 OFFSET_TEXTURE_2D(_SCALE)_NV     2D environment fetch at (s1, t1) + A (ds, dt),
//           or OFFSET_PROJECTIVE_TEXTURE_2D(_SCALE)_NV (TS3) at (s1/q1, t1/q1) + A (ds, dt)
// The _SCALE variant (specialization constant) also reads DSDT_MAG's mag, which travels in its
// own R8_UNORM image sampled at stage 0's coordinates (Vulkan has no signed+unsigned format).
#include "bindings.glsl"
#include "stage_inputs.glsl"
#include "texture_shader.glsl"

layout(constant_id = SPEC_OFFSET_SCALE) const bool offset_scale_variant = false;
layout(constant_id = SPEC_OFFSET_PROJECTIVE) const bool offset_projective = false;

layout(binding = BINDING_STAGE0_TEXTURE) uniform sampler2D dsdt_map;
layout(binding = BINDING_ENV_2D) uniform sampler2D env_map;
layout(binding = BINDING_MAG) uniform sampler2D mag_map;

// The glTexEnv state of the offset stage: OFFSET_TEXTURE_MATRIX_NV, _SCALE_NV, _BIAS_NV.
layout(push_constant) uniform OffsetState {
    vec4 matrix;
    float mag_scale;
    float mag_bias;
} offset_state;

void main() {
    vec2 st0 = stage0_coords();
    vec2 dsdt = texture(dsdt_map, st0).xy;
    vec2 base = offset_projective ? tc1.xy / tc1.w : tc1.xy;
    vec2 st = offset_coords(base, offset_state.matrix, dsdt);
    vec4 env;
    if (lod_gradients) {
        // The chain rule of st = base + A (ds, dt): the base's change, and A times the DSDT
        // map's change over one pixel's step of stage 0's coordinates, at stage 0's LOD.
        vec2 dx0 = dFdx(st0);
        vec2 dy0 = dFdy(st0);
        mat2 a = mat2(offset_state.matrix.xy, offset_state.matrix.zw);
        vec2 ddsdt_x = textureGrad(dsdt_map, st0 + dx0, dx0, dy0).xy - dsdt;
        vec2 ddsdt_y = textureGrad(dsdt_map, st0 + dy0, dx0, dy0).xy - dsdt;
        env = textureGrad(env_map, st, dFdx(base) + a * ddsdt_x, dFdy(base) + a * ddsdt_y);
    } else {
        env = texture(env_map, st);
    }
    PROBE(probe_operand, vec4(dsdt, 0.0, probe_lod(dsdt_map, st0)));
    PROBE(probe_dots, vec4(0.0));
    PROBE(probe_eye, vec4(0.0));
    PROBE(probe_lookup, vec4(st, 0.0, probe_dependent_lod(env_map, st)));
    if (offset_scale_variant) {
        float mag = texture(mag_map, st0).x;
        env.rgb *= offset_scale(mag, offset_state.mag_scale, offset_state.mag_bias);
    }
    out_color = env;
}
