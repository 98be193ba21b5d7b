// Interface numbers shared by every program. src/render/interface.rs mirrors them as Rust constants
// and a test (tests/unit.rs, bindings_match_glsl) checks that the two agree.
#ifndef BINDINGS_GLSL
#define BINDINGS_GLSL

// Descriptor bindings of set 0; a program's layout holds only those it samples.
#define BINDING_STAGE0_TEXTURE 0
#define BINDING_ENV_CUBE 1
#define BINDING_ENV_2D 2
#define BINDING_MAG 3
// The GPU set-up (glsl/setup.vert): its uniform block, read in the vertex stage, and the
// vertex probe its probe variant writes.
#define BINDING_SETUP 4
#define BINDING_VERTEX_PROBE 5

// Vertex inputs: clip-space position, then the (s, t, r, q) of texture-shader stages 0..3.
// The GPU set-up reads the same five locations as object-space position, stage-0 (s, t),
// tangent, binormal and normal.
#define LOCATION_POSITION 0
#define LOCATION_TEXCOORD0 1

// Specialization constant ids.
#define SPEC_NORMAL_FORMAT 0
#define SPEC_OFFSET_SCALE 1
#define SPEC_REFLECT_FORM 2
// 1: the defined-behaviour guard on (every real program); 0 only for the bench's cost pass.
#define SPEC_GUARD 3
// 1: stage 0's TEXTURE_2D fetch divides by q (NV_texture_shader 3.8.13.1.3); 0 is the same
// program specialised to q = 1 everywhere, where s/q = s exactly.
#define SPEC_STAGE0_PROJECTIVE 4
// 1: the offset stage is OFFSET_PROJECTIVE_TEXTURE_2D(_SCALE)_NV (NV_texture_shader3
// 3.8.13.1.24): s' = s/q + a1 ds + a3 dt, the offset not divided (D3DTTFF_PROJECTED's texbem).
#define SPEC_OFFSET_PROJECTIVE 5
// The GPU set-up's technique (SETUP_* below) and whether it evaluates the Bezier patch.
#define SPEC_SETUP_TECHNIQUE 6
#define SPEC_SETUP_PATCH 7
// 1: the dependent lookups use textureGrad with the chain rule's derivatives (scene key
// lod = "gradients"); 0: texture() with implicit LOD.
#define SPEC_LOD_GRADIENTS 8

// Values of SPEC_SETUP_TECHNIQUE: what the fragment program's stages read.
#define SETUP_REFLECT 0
#define SETUP_PER_VERTEX 1
#define SETUP_OFFSET 2
#define SETUP_DOT_TEXTURE_2D 3

// The vertex probe: per vertex, clip position then the four texture-coordinate sets.
#define VERTEX_PROBE_VECS 5

// Values of SPEC_REFLECT_FORM: the formulations of DOT_PRODUCT_REFLECT_CUBE_MAP.
#define REFLECT_FORM_DIVISION 0
#define REFLECT_FORM_NORMALIZE 1
#define REFLECT_FORM_DIVISION_FREE 2

// Values of SPEC_NORMAL_FORMAT.
#define NORMAL_FORMAT_RGB8_EXPAND 0
#define NORMAL_FORMAT_SIGNED_HILO16 1
#define NORMAL_FORMAT_FLOAT 2

#endif
