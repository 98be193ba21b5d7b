#version 450
// The per-vertex 2x2 texel matrix (OBM's dot_product_2d configuration):
//   stage 0 TEXTURE_2D                  (ds, dt, 1), signed
//   stage 1 DOT_PRODUCT                 u = (M00, M01, s) . (ds, dt, 1)
//   stage 2 DOT_PRODUCT_TEXTURE_2D      v = (M10, M11, t) . (ds, dt, 1); 2D fetch at (u, v)
#include "bindings.glsl"
#include "stage_inputs.glsl"

layout(binding = BINDING_STAGE0_TEXTURE) uniform sampler2D dsdt_one_map;
layout(binding = BINDING_ENV_2D) uniform sampler2D env_map;

void main() {
    vec3 operand = texture(dsdt_one_map, stage0_coords()).xyz;
    vec2 uv = vec2(dot(tc1.xyz, operand), dot(tc2.xyz, operand));
    PROBE(probe_operand, vec4(operand, probe_lod(dsdt_one_map, stage0_coords())));
    PROBE(probe_dots, vec4(uv, 0.0, 0.0));
    PROBE(probe_eye, vec4(0.0));
    PROBE(probe_lookup, vec4(uv, 0.0, probe_dependent_lod(env_map, uv)));
    if (lod_gradients) {
        // The chain rule of the two DOT_PRODUCTs: the rows' change, and the rows times the
        // operand's change over one pixel's step of stage 0's coordinates, at stage 0's LOD.
        vec2 st0 = stage0_coords();
        vec2 dx0 = dFdx(st0);
        vec2 dy0 = dFdy(st0);
        vec3 dop_x = textureGrad(dsdt_one_map, st0 + dx0, dx0, dy0).xyz - operand;
        vec3 dop_y = textureGrad(dsdt_one_map, st0 + dy0, dx0, dy0).xyz - operand;
        vec2 du = vec2(dot(dFdx(tc1.xyz), operand) + dot(tc1.xyz, dop_x),
                       dot(dFdx(tc2.xyz), operand) + dot(tc2.xyz, dop_x));
        vec2 dv = vec2(dot(dFdy(tc1.xyz), operand) + dot(tc1.xyz, dop_y),
                       dot(dFdy(tc2.xyz), operand) + dot(tc2.xyz, dop_y));
        out_color = textureGrad(env_map, uv, du, dv);
    } else {
        out_color = texture(env_map, uv);
    }
}
