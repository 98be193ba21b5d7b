//! The headless GPU path: upload the stage textures, build the pipeline for the scene's
//! program, draw once into an offscreen RGBA8 target with dynamic rendering, read it back.
//! One file per step of the data flow: the shader interface (`interface`), the program a draw
//! runs (`program`), creating the objects (`create`, with `parts` for their reverse order),
//! recording a frame (`record`), running it and reading it back (`readback`).

use anyhow::Result;
use ash::vk;

use crate::model::Filter;
use crate::program::{Projective, ReflectForm, Technique};
use crate::scene::Vertex;
use crate::texture::{CubeMap, NormalFormat, Texture2d};
use crate::vk::memory::{Address, Border, Buffer, Image};
use crate::vk::timing::TimestampPair;
use crate::vk::Context;

mod create;
mod interface;
mod parts;
mod program;
mod readback;
mod record;

pub use interface::*;
use parts::Parts;
pub use program::{fragment_instructions, ProgramSize};

/// A texture a stage samples, and where.
#[derive(Clone, Copy)]
pub enum TextureRef<'a> {
    D2(&'a Texture2d),
    Cube(&'a CubeMap),
}

#[derive(Clone, Copy)]
pub struct Bound<'a> {
    pub binding: u32,
    pub texture: TextureRef<'a>,
    pub address: Address,
    pub filter: Filter,
    /// The colour CLAMP_TO_BORDER reads outside the texture.
    pub border: Border,
}

/// The glTexEnv state of the offset stage, as the push-constant block of glsl/offset.frag.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OffsetState {
    pub matrix: [f32; 4],
    pub mag_scale: f32,
    pub mag_bias: f32,
}

/// Everything one draw needs; plain data, no Vulkan handles.
pub struct DrawInput<'a> {
    pub width: u32,
    pub height: u32,
    pub vertices: &'a [Vertex],
    pub indices: &'a [u32],
    pub technique: Technique,
    pub normal_format: NormalFormat,
    pub textures: Vec<Bound<'a>>,
    pub offset: OffsetState,
    pub cull_back: bool,
    pub clear: [f32; 4],
    /// Draw with the probe variant of the fragment program and read its attachments back.
    pub probes: bool,
    pub reflect_form: ReflectForm,
    pub projective: Projective,
    /// Draw a benchmark pass instead of the technique's program.
    pub pass: Option<Pass>,
}

/// The benchmark's own passes: the two floors every variant's time is divided by, and the
/// reflect program with one part cut out, so the bench can say what each part costs. None of
/// them is a correct program; `conform` never draws them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// A constant colour: rasterisation and pixel writes alone.
    FloorFill,
    /// The reflect program's two texture fetches with no math.
    FloorFetch,
    /// The reflect program without its defined-behaviour guard (SPEC_GUARD = 0).
    NoGuard,
    /// The reflect program reading its texel as the normal, no decode (SPEC_NORMAL_FORMAT =
    /// NORMAL_FORMAT_FLOAT over the scene's texture).
    NoDecode,
}

pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// With `DrawInput::probes`: per attachment, RGBA32F per pixel.
    pub probes: Option<[Vec<[f32; 4]>; PROBE_COUNT]>,
    pub gpu_ms: f64,
}

impl Frame {
    /// One probe attachment's values (with `DrawInput::probes`).
    pub fn probe(&self, probe: Probe) -> Option<&[[f32; 4]]> {
        self.probes.as_ref().map(|p| p[probe.index()].as_slice())
    }
}

/// What one frame in flight owns in the viewer: the vertices it draws (a drag rewrites a
/// slot's copy once that slot's previous frame is done) and the timestamps it writes (read
/// once the same wait has seen the frame complete).
pub struct Slot<'a> {
    pub vertices: vk::Buffer,
    pub timestamps: &'a TimestampPair,
}

/// Timings of one frame.
#[derive(Clone, Copy, Debug)]
pub struct FrameTiming {
    pub gpu_ms: f64,
    pub cpu_ms: f64,
    pub fragment_invocations: Option<u64>,
}

/// Every Vulkan object a scene's draw needs, created once so frames can be drawn repeatedly
/// (the benchmark) or once (`draw`). Each object's whole life is in this file: created in
/// `new`, used in `record`, destroyed in `destroy`.
pub struct Renderer {
    width: u32,
    height: u32,
    extent: vk::Extent2D,
    clear: [f32; 4],
    technique: Technique,
    offset: OffsetState,
    index_count: u32,
    probes: bool,
    images: Vec<Image>,
    samplers: Vec<vk::Sampler>,
    set_layout: vk::DescriptorSetLayout,
    descriptor_pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    pipeline_layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    targets: Vec<Image>,
    offsets: Vec<u64>,
    depth: Image,
    vertex_buffer: Buffer,
    index_buffer: Buffer,
    readback: Buffer,
    timestamps: TimestampPair,
    statistics: Option<vk::QueryPool>,
}

/// Draws once and reads the frame back.
pub fn draw(ctx: &Context, input: &DrawInput) -> Result<Frame> {
    let renderer = Renderer::new(ctx, input)?;
    let frame = renderer.read_back(ctx);
    renderer.destroy(ctx);
    frame
}

impl Renderer {
    /// Destroys every object, in reverse creation order.
    pub fn destroy(self, ctx: &Context) {
        drop(Parts::from_renderer(ctx, self));
    }
}
