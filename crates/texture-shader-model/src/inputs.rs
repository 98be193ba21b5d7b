//! What the model reads per vertex: the fragment stages' inputs (`Vertex`) and, for the
//! vertex program's own model (`vertex`), what glsl/setup.vert reads (`ObjectVertex`,
//! `SetupBlock`). `#[repr(C)]` and `Pod` because their bytes are the GPU's vertex and uniform
//! buffers.

/// The vec4s of a vertex's outputs: the clip position and the (s, t, r, q) of stages 0 to 3.
pub const VERTEX_PROBE_VECS: usize = 5;

/// One vertex as the vertex shader reads it: clip-space position, then the (s, t, r, q) of
/// texture-shader stages 0..3. `#[repr(C)]` and `Pod` because its bytes are the vertex buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// The clip-space position.
    pub clip: [f32; 4],
    /// The (s, t, r, q) of texture units 0 to 3.
    pub tc: [[f32; 4]; 4],
}

/// One vertex as glsl/setup.vert reads it, at the same five locations (and the same 80-byte
/// stride) as `Vertex`: object-space position (w = 1), stage 0's (s, t, 0, 1), tangent,
/// binormal, normal. On the patch, position is (u, v, 0, 1) and the frame is unused: the
/// shader evaluates the surface.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectVertex {
    /// The object-space position (w = 1), or (u, v, 0, 1) on the patch.
    pub position: [f32; 4],
    /// Stage 0's (s, t, 0, 1).
    pub st: [f32; 4],
    /// The surface tangent (dP/ds).
    pub tangent: [f32; 4],
    /// The surface binormal (dP/dt).
    pub binormal: [f32; 4],
    /// The surface normal.
    pub normal: [f32; 4],
}

/// glsl/setup.vert's uniform block, byte for byte in std140: matrices column-major, a mat3 as
/// three vec4 columns.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SetupBlock {
    /// x: 0.5 env_scale.
    pub env: [f32; 4],
    /// The modelview matrix, column-major.
    pub modelview: [[f32; 4]; 4],
    /// The projection matrix, column-major.
    pub projection: [[f32; 4]; 4],
    /// The modelview's inverse transpose (upper 3x3), which carries normals to eye space.
    pub normal_matrix: [[f32; 4]; 3],
    /// Eye space to the cube map's space.
    pub to_cube: [[f32; 4]; 3],
    /// The patch's control point (i, j) at 4 i + j.
    pub control: [[f32; 4]; 16],
}
