//! The headless GPU path: upload the stage textures, build the pipeline for the scene's
//! program, draw once into an offscreen RGBA8 target with dynamic rendering, read it back.
//! One file per step of the data flow: the shader interface (`interface`), the program a draw
//! runs (`program`), creating the objects (`create`, the buffers and descriptor set in
//! `descriptors`, with `parts` for their reverse order),
//! recording a frame (`record`), running it and reading it back (`readback`).

use anyhow::Result;
use ash::vk;

use crate::vk::memory::{Address, Border, Buffer, Image};
use crate::vk::timing::TimestampPair;
use crate::vk::Context;
use model::program::{LodMode, Projective, ReflectForm, Technique};
use model::texture::{CubeMap, NormalFormat, Texture2d};
use model::TextureFilter;
use model::{ObjectVertex, SetupBlock, Vertex, VERTEX_PROBE_VECS};

mod create;
mod descriptors;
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
    /// Its levels, level 0 first.
    D2(&'a [Texture2d]),
    Cube(&'a [CubeMap]),
}

#[derive(Clone, Copy)]
pub struct Bound<'a> {
    pub binding: u32,
    pub texture: TextureRef<'a>,
    pub address: Address,
    pub filter: TextureFilter,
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

/// The GPU set-up's inputs (`setup = "gpu"`, glsl/setup.vert): the object-space vertices it
/// draws in place of `DrawInput::vertices`, its uniform block, and whether it evaluates the
/// patch.
#[derive(Clone, Copy)]
pub struct GpuSetup<'a> {
    pub vertices: &'a [ObjectVertex],
    pub block: SetupBlock,
    pub patch: bool,
    /// Write the vertex probe: only a headless probe draw, which reads it back once. The
    /// viewer's frames in flight would all write the one buffer.
    pub probe: bool,
}

/// The renderer's copies of the set-up block: its own frames use region 0, the viewer's two
/// frame slots regions 1 and 2, so a drag never rewrites a block a frame in flight reads.
pub const SETUP_REGIONS: u32 = 3;

/// Everything one draw needs; plain data, no Vulkan handles.
pub struct DrawInput<'a> {
    pub width: u32,
    pub height: u32,
    pub vertices: &'a [Vertex],
    /// The set-up in the vertex shader; `None` passes `vertices` through.
    pub setup: Option<GpuSetup<'a>>,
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
    pub lod: LodMode,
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
    /// floor.fetch reading every input the reflect program reads, summed into the cube's
    /// coordinate: the interpolation the stages cannot do without.
    Inputs,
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
    /// With `DrawInput::probes` and the GPU set-up: per vertex, its clip position and four
    /// texture-coordinate sets as the vertex shader wrote them.
    pub vertex_probe: Option<Vec<[[f32; 4]; VERTEX_PROBE_VECS]>>,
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
    /// The set-up block region it reads (GPU set-up only; 0 is the renderer's own).
    pub setup_region: u32,
}

/// The GPU set-up's buffers: `SETUP_REGIONS` copies of the block, `stride` bytes apart (bound
/// at a dynamic offset), and the vertex probe of a probe renderer.
pub(crate) struct SetupBuffers {
    uniform: Buffer,
    stride: u64,
    probe: Option<Buffer>,
}

/// Timings of one frame.
#[derive(Clone, Copy, Debug)]
pub struct FrameTiming {
    pub gpu_ms: f64,
    pub cpu_ms: f64,
    pub fragment_invocations: Option<u64>,
}

/// Every Vulkan object a scene's draw needs, created once so frames can be drawn repeatedly
/// (the benchmark) or once (`draw`). Created in create.rs (`Renderer::new`, the buffers and
/// descriptors in descriptors.rs), recorded in record.rs, submitted and read back in
/// readback.rs, and destroyed, in reverse creation order, by the one list in parts.rs.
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
    setup: Option<SetupBuffers>,
}

/// Draws once and reads the frame back.
pub fn draw(ctx: &Context, input: &DrawInput) -> Result<Frame> {
    let renderer = Renderer::new(ctx, input)?;
    let frame = renderer.read_back(ctx);
    renderer.destroy(ctx);
    frame
}

impl Renderer {
    /// Rewrites the set-up block of `region` (the viewer's drag, for a slot whose previous
    /// frame is done); nothing without the GPU set-up.
    pub fn write_setup(&mut self, region: u32, block: &SetupBlock) -> Result<()> {
        let Some(setup) = self.setup.as_mut() else {
            return Ok(());
        };
        let at = (u64::from(region) * setup.stride) as usize;
        let bytes = bytemuck::bytes_of(block);
        // Host write -> uniform read: the memory is HOST_COHERENT and the write precedes the
        // vkQueueSubmit of the frame that reads it (Vulkan "Host Write Ordering Guarantees"),
        // so no barrier is needed; the caller waited for the region's previous reader.
        setup.uniform.mapped_mut()?[at..at + bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    /// Destroys every object, in reverse creation order.
    pub fn destroy(self, ctx: &Context) {
        drop(Parts::from_renderer(ctx, self));
    }
}
