#version 450
// The per-vertex set-up on the GPU (`setup = "gpu"`), as the paper's demos ran it in an
// NV_vertex_program: from object-space position and frame, and the draw's matrices, each
// technique's texture coordinates. The model's vertex.rs holds the same program in interval
// arithmetic, and src/scene/setup.rs the CPU set-up it replaces.
#include "bindings.glsl"

layout(constant_id = SPEC_SETUP_TECHNIQUE) const int SETUP_TECHNIQUE = SETUP_REFLECT;
// 1: in_position.xy is the patch's (u, v), and the shader evaluates the bicubic Bezier patch
// and its frame (the demo's NV_evaluators work); the frame inputs are unused.
layout(constant_id = SPEC_SETUP_PATCH) const int SETUP_PATCH = 0;

layout(location = LOCATION_POSITION) in vec4 in_position;
layout(location = LOCATION_TEXCOORD0 + 0) in vec4 in_st;
layout(location = LOCATION_TEXCOORD0 + 1) in vec4 in_tangent;
layout(location = LOCATION_TEXCOORD0 + 2) in vec4 in_binormal;
layout(location = LOCATION_TEXCOORD0 + 3) in vec4 in_normal;

// src/scene/gpu_setup.rs, SetupBlock, mirrors this block byte for byte (std140: a mat3 is
// three vec4 columns).
layout(set = 0, binding = BINDING_SETUP, std140) uniform Setup {
    // x: half the sphere-map scale, 0.5 env_scale.
    vec4 env;
    mat4 modelview;
    mat4 projection;
    // M^-T, the paper's "upper 3x3 of the inverse transpose of the MODELVIEW matrix".
    mat3 normal_matrix;
    // Eye -> cube-map space, the per-vertex texture matrix.
    mat3 to_cube;
    // The patch's control point (i, j) at 4 i + j.
    vec4 control[16];
} u;

#ifdef PROBES
layout(set = 0, binding = BINDING_VERTEX_PROBE, std430) writeonly buffer VertexProbe {
    vec4 values[];
} probe;
#endif

layout(location = 0) out vec4 tc0;
layout(location = 1) out vec4 tc1;
layout(location = 2) out vec4 tc2;
layout(location = 3) out vec4 tc3;

struct Surface {
    vec3 p;
    vec3 t;
    vec3 b;
    vec3 n;
};

vec4 bernstein(float x) {
    float s = 1.0 - x;
    return vec4(s * s * s, 3.0 * x * s * s, 3.0 * x * x * s, x * x * x);
}

// d/dx of the cubic Bernstein basis, with its factor 3.
vec4 d_bernstein(float x) {
    float s = 1.0 - x;
    return vec4(-3.0 * s * s, 3.0 * s * s - 6.0 * x * s, 6.0 * x * s - 3.0 * x * x, 3.0 * x * x);
}

// The patch at (u, v): T = dp/du, N = dp/du x dp/dv, B = N x T, normalised (src/scene/mesh.rs).
Surface patch_surface(vec2 uv) {
    vec4 bu = bernstein(uv.x);
    vec4 bv = bernstein(uv.y);
    vec4 du = d_bernstein(uv.x);
    vec4 dv = d_bernstein(uv.y);
    vec3 p = vec3(0.0);
    vec3 pu = vec3(0.0);
    vec3 pv = vec3(0.0);
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            vec3 c = u.control[4 * i + j].xyz;
            p += (bu[i] * bv[j]) * c;
            pu += (du[i] * bv[j]) * c;
            pv += (bu[i] * dv[j]) * c;
        }
    }
    vec3 t = normalize(pu);
    vec3 n = normalize(cross(pu, pv));
    return Surface(p, t, cross(n, t), n);
}

void main() {
    Surface s = SETUP_PATCH != 0
        ? patch_surface(in_position.xy)
        : Surface(in_position.xyz, in_tangent.xyz, in_binormal.xyz, in_normal.xyz);
    vec4 eye = u.modelview * vec4(s.p, 1.0);
    gl_Position = u.projection * eye;
    vec3 n_eye = u.normal_matrix * s.n;
    float half_scale = u.env.x;
    tc0 = in_st;
    tc1 = vec4(0.0);
    tc2 = vec4(0.0);
    tc3 = vec4(0.0);
    if (SETUP_TECHNIQUE == SETUP_REFLECT) {
        // The texel-matrix rows T = C M^-T [T B N] and the eye vector e = -C p_eye (paper,
        // "Reflective Bump Mapping": the vertex program's texture coordinates 1..3).
        vec3 e = -(u.to_cube * eye.xyz);
        mat3 cn = u.to_cube * u.normal_matrix;
        vec3 tt = cn * s.t;
        vec3 bb = cn * s.b;
        vec3 nn = cn * s.n;
        tc1 = vec4(tt.x, bb.x, nn.x, e.x);
        tc2 = vec4(tt.y, bb.y, nn.y, e.y);
        tc3 = vec4(tt.z, bb.z, nn.z, e.z);
    } else if (SETUP_TECHNIQUE == SETUP_PER_VERTEX) {
        // GL's REFLECTION_MAP texgen, r = u - 2 n (n.u), then the texture matrix C.
        vec3 uu = normalize(eye.xyz);
        vec3 nn = normalize(n_eye);
        vec3 r = u.to_cube * (uu - 2.0 * nn * dot(nn, uu));
        tc0 = vec4(r, 1.0);
    } else if (SETUP_TECHNIQUE == SETUP_OFFSET) {
        // Sphere-map coordinates of the vertex normal.
        vec3 nn = normalize(n_eye);
        tc1 = vec4(0.5 + half_scale * nn.x, 0.5 + half_scale * nn.y, 0.0, 1.0);
    } else {
        // DOT_PRODUCT_TEXTURE_2D's per-vertex 2x2 matrix: the eye-space tangent and binormal,
        // scaled like the normal's xy, beside the sphere-map coordinates.
        float len = length(n_eye);
        vec3 nn = n_eye / len;
        float k = half_scale / len;
        vec3 tt = (u.normal_matrix * s.t) * k;
        vec3 bb = (u.normal_matrix * s.b) * k;
        tc1 = vec4(tt.x, bb.x, 0.5 + half_scale * nn.x, 0.0);
        tc2 = vec4(tt.y, bb.y, 0.5 + half_scale * nn.y, 0.0);
    }
#ifdef PROBES
    int at = gl_VertexIndex * VERTEX_PROBE_VECS;
    probe.values[at] = gl_Position;
    probe.values[at + 1] = tc0;
    probe.values[at + 2] = tc1;
    probe.values[at + 3] = tc2;
    probe.values[at + 4] = tc3;
#endif
}
