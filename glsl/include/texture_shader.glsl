// Decode and stage functions of NV_texture_shader, in the order of operations that the CPU
// model (its stages.rs) mirrors.
#ifndef TEXTURE_SHADER_GLSL
#define TEXTURE_SHADER_GLSL

// EXPAND_NORMAL_NV mapping of an all-unsigned RGBA texel (NV_texture_shader 3.8.13.1.14):
// 2c - 1 per component; 0 is not representable in 8 bits.
vec3 expand_normal(vec3 c) {
    return 2.0 * c - 1.0;
}

// Signed HILO dot-product operand (NV_texture_shader 3.8.13.1.14, revision of 2001-03-29): the
// third component is rebuilt from the *filtered* (hi, lo), clamped at the rim of the unit disc.
vec3 signed_hilo_normal(vec2 hilo) {
    return vec3(hilo, sqrt(max(0.0, 1.0 - hilo.x * hilo.x - hilo.y * hilo.y)));
}

// DOT_PRODUCT_REFLECT_CUBE_MAP_NV (3.8.13.1.18): R = 2 (N.E)/(N.N) N - E, with N the three
// DOT_PRODUCT results and E the q coordinates of stages 1..3. Neither N nor E is normalized:
// R is homogeneous of degree 0 in N and degree 1 in E. Four formulations of the same R:
vec3 reflect_division(vec3 n, vec3 e) {
    float k = 2.0 * dot(n, e) / dot(n, n);
    return k * n - e;
}

// GLSL's reflect() of the incident -E about the unit normal: -E - 2 (n.(-E)) n = 2 n (n.E) - E.
vec3 reflect_normalize(vec3 n, vec3 e) {
    return reflect(-e, normalize(n));
}

// (N.N) R = 2 N (N.E) - E (N.N): the same direction scaled by N.N > 0, with no division.
vec3 reflect_division_free(vec3 n, vec3 e) {
    return 2.0 * n * dot(n, e) - e * dot(n, n);
}

// lod = "gradients": the chain rule of the division form R = k N - E, k = 2 (N.E)/(N.N), for
// changes dN of N and dE of E: dR = dk N + k dN - dE with
// dk = 2 (dN.E + N.dE - k N.dN) / (N.N). The model's gradients.rs evaluates the same sum.
vec3 reflect_gradient(vec3 n, vec3 e, vec3 dn, vec3 de) {
    float nn = dot(n, n);
    float k = 2.0 * dot(n, e) / nn;
    float dk = 2.0 * (dot(dn, e) + dot(n, de) - k * dot(n, dn)) / nn;
    return dk * n + k * dn - de;
}

#ifdef REFLECT_FP16
// The division form in explicit fp16 arithmetic (shaderFloat16), a degraded variant; only
// glsl/reflect_fp16.frag declares the Float16 capability.
vec3 reflect_fp16(vec3 n, vec3 e) {
    f16vec3 n16 = f16vec3(n);
    f16vec3 e16 = f16vec3(e);
    float16_t k = float16_t(2.0) * dot(n16, e16) / dot(n16, n16);
    return vec3(k * n16 - e16);
}
#endif

// NV_texture_shader leaves N = 0 and E = 0 undefined (GL 1.3 section 2.1.1: division by zero
// is unspecified). Defined here, for every formulation: a direction that is not finite and
// non-zero becomes -E (a degenerate normal reflects nothing), and if that is zero too, -Z.
// So no NaN, Inf or zero vector reaches the cube lookup (docs/error-bounds.md).
//
// Branch-free: |c| < +Inf is false for an infinite or NaN c (an ordered comparison, SPIR-V
// OpFOrdLessThan), and mix() with a boolean vector is a select (OpSelect), so the driver gets
// no divergent control flow; llvmpipe's SIMD pays for both sides of a branch.
bool usable_direction(vec3 v) {
    const float INF = uintBitsToFloat(0x7f800000u);
    return all(lessThan(abs(v), vec3(INF))) && any(notEqual(v, vec3(0.0)));
}

vec3 defined_direction(vec3 r, vec3 e) {
    vec3 fallback = mix(vec3(0.0, 0.0, -1.0), -e, bvec3(usable_direction(-e)));
    return mix(fallback, r, bvec3(usable_direction(r)));
}

// OFFSET_TEXTURE_2D_NV (3.8.13.1.8): (s', t') = (s, t) + A (ds, dt), A = [a1 a3; a2 a4] given
// column-major as (a1, a2, a3, a4), which is exactly GLSL's mat2 constructor order.
vec2 offset_coords(vec2 st, vec4 a, vec2 dsdt) {
    return st + mat2(a.xy, a.zw) * dsdt;
}

// OFFSET_TEXTURE_2D_SCALE_NV (3.8.13.1.9): RGB factor clamp(bias + scale * mag, 0, 1).
float offset_scale(float mag, float scale, float bias) {
    return clamp(bias + scale * mag, 0.0, 1.0);
}

#endif
