//! The shader interface, mirrored from glsl/include/bindings.glsl and stage_inputs.glsl:
//! binding numbers, vertex locations, specialization constants, target formats. tests/unit.rs
//! checks that the two sides agree.

use ash::vk;

pub const BINDING_STAGE0_TEXTURE: u32 = 0;
pub const BINDING_ENV_CUBE: u32 = 1;
pub const BINDING_ENV_2D: u32 = 2;
pub const BINDING_MAG: u32 = 3;
pub const BINDING_SETUP: u32 = 4;
pub const BINDING_VERTEX_PROBE: u32 = 5;
pub const LOCATION_POSITION: u32 = 0;
pub const LOCATION_TEXCOORD0: u32 = 1;
pub const SPEC_NORMAL_FORMAT: u32 = 0;
pub const SPEC_OFFSET_SCALE: u32 = 1;
pub const SPEC_REFLECT_FORM: u32 = 2;
pub const SPEC_GUARD: u32 = 3;
pub const SPEC_STAGE0_PROJECTIVE: u32 = 4;
pub const SPEC_OFFSET_PROJECTIVE: u32 = 5;
pub const SPEC_SETUP_TECHNIQUE: u32 = 6;
pub const SPEC_SETUP_PATCH: u32 = 7;
pub const SPEC_LOD_GRADIENTS: u32 = 8;
pub const SETUP_REFLECT: i32 = 0;
pub const SETUP_PER_VERTEX: i32 = 1;
pub const SETUP_OFFSET: i32 = 2;
pub const SETUP_DOT_TEXTURE_2D: i32 = 3;

pub const REFLECT_FORM_DIVISION: i32 = 0;
pub const REFLECT_FORM_NORMALIZE: i32 = 1;
pub const REFLECT_FORM_DIVISION_FREE: i32 = 2;
pub const NORMAL_FORMAT_RGB8_EXPAND: i32 = 0;
pub const NORMAL_FORMAT_SIGNED_HILO16: i32 = 1;
pub const NORMAL_FORMAT_FLOAT: i32 = 2;

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The number of probe attachments (glsl/include/stage_inputs.glsl): operand, dots, eye,
/// lookup.
pub const PROBE_COUNT: usize = 4;

/// A probe attachment, in attachment order after the colour target (1..=4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Probe {
    /// The stage-0 operand the program read (the decoded normal, or (ds, dt)).
    Operand,
    /// The texel-matrix dot products.
    Dots,
    /// The eye vector.
    Eye,
    /// The coordinates of the dependent lookup (R, or (s', t')).
    Lookup,
}

impl Probe {
    pub const ALL: [Probe; PROBE_COUNT] = [Probe::Operand, Probe::Dots, Probe::Eye, Probe::Lookup];

    /// Its index in `Frame::probes`.
    pub fn index(self) -> usize {
        self as usize
    }
}
pub const PROBE_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
