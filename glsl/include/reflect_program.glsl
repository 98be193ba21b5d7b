// The reflect program's body, shared by glsl/reflect.frag and glsl/reflect_fp16.frag.
// True reflective bump mapping, the paper's "basic shader configuration":
//   stage 0 TEXTURE_2D                 normal map
//   stage 1 DOT_PRODUCT                n'.x = (s1, t1, r1) . n
//   stage 2 DOT_PRODUCT                n'.y = (s2, t2, r2) . n
//   stage 3 DOT_PRODUCT_REFLECT_CUBE_MAP  e = (q1, q2, q3); cube fetch at R(n', e)
#include "bindings.glsl"
#include "stage_inputs.glsl"
#include "texture_shader.glsl"

layout(constant_id = SPEC_NORMAL_FORMAT) const int normal_format = NORMAL_FORMAT_RGB8_EXPAND;
layout(constant_id = SPEC_REFLECT_FORM) const int reflect_form = REFLECT_FORM_DIVISION;
layout(constant_id = SPEC_GUARD) const bool guard = true;

layout(binding = BINDING_STAGE0_TEXTURE) uniform sampler2D normal_map;
layout(binding = BINDING_ENV_CUBE) uniform samplerCube env_cube;

// The dot-product operand of a stage-0 texel: signed HILO rebuilds z, RGB8 expands 2c - 1, a
// float map holds n itself.
vec3 operand_of(vec4 texel) {
    return normal_format == NORMAL_FORMAT_SIGNED_HILO16 ? signed_hilo_normal(texel.xy)
        : normal_format == NORMAL_FORMAT_FLOAT ? texel.xyz
        : expand_normal(texel.rgb);
}

// lod = "gradients": dR along x or y by the chain rule. The rows and the eye change by the
// quad's differences of the interpolated inputs (smooth over the triangle, so a helper's
// values are the plane's); the fetched normal by `dn`, the normal map one step of (s, t)
// further on less n. A scale k of R leaves the face coordinates' derivatives unchanged when
// dR is scaled with it (the k terms cancel in "Cube Map Derivative Transformation"), so the
// division-free R = (N.N) R_div takes (N.N) dR_div; where the guard replaced R by -E, -dE.
vec3 r_gradient(vec3 n, vec3 dn, vec3 n_prime, vec3 e, bool replaced, bool along_x) {
    vec4 d1 = along_x ? dFdx(tc1) : dFdy(tc1);
    vec4 d2 = along_x ? dFdx(tc2) : dFdy(tc2);
    vec4 d3 = along_x ? dFdx(tc3) : dFdy(tc3);
    vec3 rows_change = vec3(dot(d1.xyz, n), dot(d2.xyz, n), dot(d3.xyz, n));
    vec3 normal_change = vec3(dot(tc1.xyz, dn), dot(tc2.xyz, dn), dot(tc3.xyz, dn));
    vec3 dn_prime = rows_change + normal_change;
    vec3 de = vec3(d1.w, d2.w, d3.w);
    float scale = reflect_form == REFLECT_FORM_DIVISION_FREE ? dot(n_prime, n_prime) : 1.0;
    vec3 dr = scale * reflect_gradient(n_prime, e, dn_prime, de);
    return mix(dr, -de, bvec3(replaced));
}

// The fetched normal's change over one pixel's step of stage 0's (s, t): the normal map at
// st + step, with stage 0's derivatives (so at its LOD), less n.
vec3 normal_change(vec3 n, vec2 st, vec2 step, vec2 st_dx, vec2 st_dy) {
    return operand_of(textureGrad(normal_map, st + step, st_dx, st_dy)) - n;
}

void main() {
    vec4 texel = texture(normal_map, stage0_coords());
    vec3 n = operand_of(texel);

    vec3 n_prime = vec3(dot(tc1.xyz, n), dot(tc2.xyz, n), dot(tc3.xyz, n));
    vec3 e = vec3(tc1.w, tc2.w, tc3.w);
    vec3 r;
#ifdef REFLECT_FP16
    r = reflect_fp16(n_prime, e);
#else
    if (reflect_form == REFLECT_FORM_NORMALIZE) {
        r = reflect_normalize(n_prime, e);
    } else if (reflect_form == REFLECT_FORM_DIVISION_FREE) {
        r = reflect_division_free(n_prime, e);
    } else {
        r = reflect_division(n_prime, e);
    }
#endif
    bool replaced = guard && !usable_direction(r);
    if (guard) {
        r = defined_direction(r, e);
    }
    PROBE(probe_operand, vec4(n, probe_lod(normal_map, stage0_coords())));
    PROBE(probe_dots, vec4(n_prime, 0.0));
    PROBE(probe_eye, vec4(e, 0.0));
    PROBE(probe_lookup, vec4(r, probe_dependent_lod(env_cube, r)));
    if (lod_gradients) {
        vec2 st = stage0_coords();
        vec2 st_dx = dFdx(st);
        vec2 st_dy = dFdy(st);
        vec3 dn_x = normal_change(n, st, st_dx, st_dx, st_dy);
        vec3 dn_y = normal_change(n, st, st_dy, st_dx, st_dy);
        out_color = textureGrad(env_cube, r, r_gradient(n, dn_x, n_prime, e, replaced, true),
                                r_gradient(n, dn_y, n_prime, e, replaced, false));
    } else {
        out_color = texture(env_cube, r);
    }
}
