//! The headless GPU path: upload the stage textures, build the pipeline for the scene's
//! program, draw once into an offscreen RGBA8 target with dynamic rendering, read it back.
//! Every Vulkan object this needs is created and destroyed in `draw`, top to bottom.

use anyhow::{Context as _, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::model::Filter;
use crate::program::{ReflectForm, Technique};
use crate::scene::Vertex;
use crate::texture::{CubeMap, NormalFormat, Texture2d};
use crate::vk::inject;
use crate::vk::memory::{create_sampler, Address, Buffer, Image};
use crate::vk::shaders;
use crate::vk::sync::{image_barrier, memory_barrier, pipeline_barrier};
use crate::vk::timing::TimestampPair;
use crate::vk::Context;

// Mirrors glsl/include/bindings.glsl; tests/unit.rs checks that they agree.
mod parts;
use parts::Parts;

pub const BINDING_STAGE0_TEXTURE: u32 = 0;
pub const BINDING_ENV_CUBE: u32 = 1;
pub const BINDING_ENV_2D: u32 = 2;
pub const BINDING_MAG: u32 = 3;
pub const LOCATION_POSITION: u32 = 0;
pub const LOCATION_TEXCOORD0: u32 = 1;
pub const SPEC_NORMAL_FORMAT: u32 = 0;
pub const SPEC_OFFSET_SCALE: u32 = 1;
pub const SPEC_REFLECT_FORM: u32 = 2;
pub const REFLECT_FORM_DIVISION: i32 = 0;
pub const REFLECT_FORM_NORMALIZE: i32 = 1;
pub const REFLECT_FORM_DIVISION_FREE: i32 = 2;
pub const NORMAL_FORMAT_RGB8_EXPAND: i32 = 0;
pub const NORMAL_FORMAT_SIGNED_HILO16: i32 = 1;
pub const NORMAL_FORMAT_FLOAT: i32 = 2;

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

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
}

/// The glTexEnv state of the offset stage, as the push-constant block of glsl/offset.frag.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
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
    pub filter: Filter,
    pub cull_back: bool,
    pub clear: [f32; 4],
    /// Draw with the probe variant of the fragment program and read its attachments back.
    pub probes: bool,
    pub reflect_form: ReflectForm,
    /// Draw a benchmark floor instead of the technique's program.
    pub floor: Option<Floor>,
}

/// The benchmark's floor passes, which every variant's time is divided by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Floor {
    /// A constant colour: rasterisation and pixel writes alone.
    Fill,
    /// The reflect program's two texture fetches with no math.
    Fetch,
}

/// The size of the fragment program a draw would use, in SPIR-V instructions (before
/// specialization, so every branch of a formulation switch counts).
pub fn fragment_instructions(input: &DrawInput) -> usize {
    shaders::instruction_count(fragment_program(input).1)
}

/// The fragment program of a technique: its SPIR-V (plain or probe variant) and its
/// specialization constants.
fn fragment_program(input: &DrawInput) -> (&'static str, &'static [u8], Vec<(u32, i32)>) {
    let pick = |plain, probes| if input.probes { probes } else { plain };
    match input.floor {
        Some(Floor::Fill) => return ("floor_fill.frag", shaders::FLOOR_FILL_FRAG, vec![]),
        Some(Floor::Fetch) => return ("floor_fetch.frag", shaders::FLOOR_FETCH_FRAG, vec![]),
        None => {}
    }
    match input.technique {
        Technique::Reflect => {
            let format = match input.normal_format {
                NormalFormat::Rgb8 => NORMAL_FORMAT_RGB8_EXPAND,
                NormalFormat::Hilo8 | NormalFormat::Hilo16 => NORMAL_FORMAT_SIGNED_HILO16,
                NormalFormat::Rgba16f => NORMAL_FORMAT_FLOAT,
            };
            let form = match input.reflect_form {
                ReflectForm::Division | ReflectForm::Fp16 => REFLECT_FORM_DIVISION,
                ReflectForm::Normalize => REFLECT_FORM_NORMALIZE,
                ReflectForm::DivisionFree => REFLECT_FORM_DIVISION_FREE,
            };
            let constants = vec![(SPEC_NORMAL_FORMAT, format), (SPEC_REFLECT_FORM, form)];
            if input.reflect_form == ReflectForm::Fp16 {
                (
                    "reflect_fp16.frag",
                    pick(
                        shaders::REFLECT_FP16_FRAG,
                        shaders::REFLECT_FP16_PROBES_FRAG,
                    ),
                    constants,
                )
            } else {
                (
                    "reflect.frag",
                    pick(shaders::REFLECT_FRAG, shaders::REFLECT_PROBES_FRAG),
                    constants,
                )
            }
        }
        Technique::PerVertex => (
            "per_vertex.frag",
            pick(shaders::PER_VERTEX_FRAG, shaders::PER_VERTEX_PROBES_FRAG),
            vec![],
        ),
        Technique::Offset | Technique::OffsetScale => {
            let scale = i32::from(input.technique == Technique::OffsetScale);
            (
                "offset.frag",
                pick(shaders::OFFSET_FRAG, shaders::OFFSET_PROBES_FRAG),
                vec![(SPEC_OFFSET_SCALE, scale)],
            )
        }
        Technique::DotTexture2d => (
            "dot_texture_2d.frag",
            pick(
                shaders::DOT_TEXTURE_2D_FRAG,
                shaders::DOT_TEXTURE_2D_PROBES_FRAG,
            ),
            vec![],
        ),
    }
}

fn uses_push_constants(t: Technique) -> bool {
    // A floor program declares no push constants, but the offset techniques' layout does: the
    // push is harmless there, so only the technique decides.
    matches!(t, Technique::Offset | Technique::OffsetScale)
}

/// The number of probe attachments (glsl/include/stage_inputs.glsl): operand, dots, eye,
/// lookup.
pub const PROBE_COUNT: usize = 4;
pub const PROBE_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// With `DrawInput::probes`: per attachment, RGBA32F per pixel.
    pub probes: Option<[Vec<[f32; 4]>; PROBE_COUNT]>,
    pub gpu_ms: f64,
}

fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: T is a #[repr(C)] plain-old-data type (Vertex or u32) without padding bytes.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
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
    /// Creates every object of a draw: textures, descriptors, the pipeline, the targets, the
    /// vertex data, the read-back buffer and the queries.
    pub fn new(ctx: &Context, input: &DrawInput) -> Result<Self> {
        let device = &ctx.device;
        let extent = vk::Extent2D {
            width: input.width,
            height: input.height,
        };

        // The stages' textures, each with its own sampler (filter and address mode); a cube's six
        // layers go in Vulkan order +X -X +Y -Y +Z -Z.
        let mut parts = Parts::new(ctx);
        for bound in &input.textures {
            let image = match bound.texture {
                TextureRef::D2(t) => Image::sampled_with_data(
                    ctx,
                    &format!("binding {} 2D", bound.binding),
                    t.format.vk_format(),
                    vk::Extent2D {
                        width: t.width,
                        height: t.height,
                    },
                    &[&t.bytes],
                )?,
                TextureRef::Cube(c) => {
                    let faces: Vec<&[u8]> = c.faces.iter().map(Vec::as_slice).collect();
                    Image::sampled_with_data(
                        ctx,
                        &format!("binding {} cube", bound.binding),
                        vk::Format::R8G8B8A8_UNORM,
                        vk::Extent2D {
                            width: c.size,
                            height: c.size,
                        },
                        &faces,
                    )?
                }
            };
            parts.images.push(image);
            let filter = match input.filter {
                Filter::Linear => vk::Filter::LINEAR,
                Filter::Nearest => vk::Filter::NEAREST,
            };
            inject::step("renderer.sampler")?;
            parts
                .samplers
                .push(create_sampler(ctx, filter, bound.address)?);
        }

        // One set with the program's textures, all read in the fragment stage.
        let set_layout = {
            let bindings: Vec<_> = input
                .textures
                .iter()
                .map(|b| {
                    vk::DescriptorSetLayoutBinding::default()
                        .binding(b.binding)
                        .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                        .descriptor_count(1)
                        .stage_flags(vk::ShaderStageFlags::FRAGMENT)
                })
                .collect();
            let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
            inject::step("renderer.set-layout")?;
            unsafe { device.create_descriptor_set_layout(&info, None) }
                .context("vkCreateDescriptorSetLayout")?
        };
        parts.set_layout = set_layout;
        let descriptor_pool = {
            let sizes = [vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(input.textures.len() as u32)];
            let info = vk::DescriptorPoolCreateInfo::default()
                .max_sets(1)
                .pool_sizes(&sizes);
            inject::step("renderer.descriptor-pool")?;
            unsafe { device.create_descriptor_pool(&info, None) }
                .context("vkCreateDescriptorPool")?
        };
        parts.descriptor_pool = descriptor_pool;
        let set = {
            let layouts = [set_layout];
            let info = vk::DescriptorSetAllocateInfo::default()
                .descriptor_pool(descriptor_pool)
                .set_layouts(&layouts);
            // Freed with its pool.
            inject::step("renderer.descriptor-set")?;
            unsafe { device.allocate_descriptor_sets(&info) }.context("vkAllocateDescriptorSets")?
                [0]
        };
        {
            let infos: Vec<[vk::DescriptorImageInfo; 1]> = parts
                .images
                .iter()
                .zip(&parts.samplers)
                .map(|(image, &sampler)| {
                    [vk::DescriptorImageInfo::default()
                        .sampler(sampler)
                        .image_view(image.view)
                        .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
                })
                .collect();
            let writes: Vec<_> = input
                .textures
                .iter()
                .zip(&infos)
                .map(|(b, info)| {
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(b.binding)
                        .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                        .image_info(info)
                })
                .collect();
            unsafe { device.update_descriptor_sets(&writes, &[]) };
        }

        let pipeline_layout = {
            let layouts = [set_layout];
            let push = [vk::PushConstantRange::default()
                .stage_flags(vk::ShaderStageFlags::FRAGMENT)
                .size(std::mem::size_of::<OffsetState>() as u32)];
            let push: &[vk::PushConstantRange] = if uses_push_constants(input.technique) {
                &push
            } else {
                &[]
            };
            let info = vk::PipelineLayoutCreateInfo::default()
                .set_layouts(&layouts)
                .push_constant_ranges(push);
            inject::step("renderer.pipeline-layout")?;
            unsafe { device.create_pipeline_layout(&info, None) }
                .context("vkCreatePipelineLayout")?
        };
        parts.pipeline_layout = pipeline_layout;

        // The colour target, then the probe attachments in the program's output locations.
        let target_formats: Vec<vk::Format> = std::iter::once(COLOR_FORMAT)
            .chain(std::iter::repeat_n(
                PROBE_FORMAT,
                if input.probes { PROBE_COUNT } else { 0 },
            ))
            .collect();

        // The technique's fragment program, specialised by its constants.
        let pipeline = {
            let (frag_name, frag_spirv, constants) = fragment_program(input);
            inject::step("renderer.vertex-module")?;
            let vert =
                shaders::create_module(ctx, "texture_shader.vert", shaders::TEXTURE_SHADER_VERT)?;
            // The module's name as build.rs wrote it, so REFLECTBUMP_SPIRV_DIR can replace it.
            let module_name = if input.probes && input.floor.is_none() {
                format!("{frag_name}.probes")
            } else {
                frag_name.to_string()
            };
            let frag = inject::step("renderer.fragment-module")
                .and_then(|()| shaders::create_module(ctx, &module_name, frag_spirv))
                .inspect_err(|_| unsafe { device.destroy_shader_module(vert, None) })?;
            let spec_entries: Vec<_> = constants
                .iter()
                .enumerate()
                .map(|(i, &(id, _))| {
                    vk::SpecializationMapEntry::default()
                        .constant_id(id)
                        .offset(4 * i as u32)
                        .size(4)
                })
                .collect();
            let spec_data: Vec<u8> = constants
                .iter()
                .flat_map(|&(_, v)| v.to_ne_bytes())
                .collect();
            let spec = vk::SpecializationInfo::default()
                .map_entries(&spec_entries)
                .data(&spec_data);
            let stages = [
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::VERTEX)
                    .module(vert)
                    .name(c"main"),
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(frag)
                    .name(c"main")
                    .specialization_info(&spec),
            ];
            let vertex_bindings = [vk::VertexInputBindingDescription::default()
                .binding(0)
                .stride(std::mem::size_of::<Vertex>() as u32)
                .input_rate(vk::VertexInputRate::VERTEX)];
            let mut vertex_attributes = vec![vk::VertexInputAttributeDescription::default()
                .location(LOCATION_POSITION)
                .binding(0)
                .format(vk::Format::R32G32B32A32_SFLOAT)
                .offset(std::mem::offset_of!(Vertex, clip) as u32)];
            for set in 0..4u32 {
                vertex_attributes.push(
                    vk::VertexInputAttributeDescription::default()
                        .location(LOCATION_TEXCOORD0 + set)
                        .binding(0)
                        .format(vk::Format::R32G32B32A32_SFLOAT)
                        .offset((std::mem::offset_of!(Vertex, tc) + 16 * set as usize) as u32),
                );
            }
            let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
                .vertex_binding_descriptions(&vertex_bindings)
                .vertex_attribute_descriptions(&vertex_attributes);
            let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
                .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
            let viewport = vk::PipelineViewportStateCreateInfo::default()
                .viewport_count(1)
                .scissor_count(1);
            // Meshes are counter-clockwise seen from outside and the projection keeps the image
            // upright, so front faces are CCW in framebuffer space (Vulkan "Basic Polygon
            // Rasterization"); the CPU model culls by the same area sign.
            let cull = if input.cull_back {
                vk::CullModeFlags::BACK
            } else {
                vk::CullModeFlags::NONE
            };
            let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
                .polygon_mode(vk::PolygonMode::FILL)
                .cull_mode(cull)
                .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
                .line_width(1.0);
            let multisample = vk::PipelineMultisampleStateCreateInfo::default()
                .rasterization_samples(vk::SampleCountFlags::TYPE_1);
            let depth = vk::PipelineDepthStencilStateCreateInfo::default()
                .depth_test_enable(true)
                .depth_write_enable(true)
                .depth_compare_op(vk::CompareOp::LESS);
            let blend_attachments = vec![
                vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(vk::ColorComponentFlags::RGBA);
                target_formats.len()
            ];
            let blend =
                vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
            let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
            let dynamic =
                vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
            let mut rendering = vk::PipelineRenderingCreateInfo::default()
                .color_attachment_formats(&target_formats)
                .depth_attachment_format(DEPTH_FORMAT);
            let info = vk::GraphicsPipelineCreateInfo::default()
                .stages(&stages)
                .vertex_input_state(&vertex_input)
                .input_assembly_state(&input_assembly)
                .viewport_state(&viewport)
                .rasterization_state(&rasterization)
                .multisample_state(&multisample)
                .depth_stencil_state(&depth)
                .color_blend_state(&blend)
                .dynamic_state(&dynamic)
                .layout(pipeline_layout)
                .push_next(&mut rendering);
            let created = inject::step("renderer.pipeline").map(|()| unsafe {
                device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
            });
            // The modules are only needed while the pipeline is created.
            unsafe {
                device.destroy_shader_module(vert, None);
                device.destroy_shader_module(frag, None);
            }
            created?
                .map_err(|(_, e)| e)
                .context("vkCreateGraphicsPipelines")?[0]
        };
        parts.pipeline = pipeline;

        for (i, &format) in target_formats.iter().enumerate() {
            let name = if i == 0 {
                "colour target".to_string()
            } else {
                format!("probe {i}")
            };
            let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
            let target = Image::new(ctx, &name, format, extent, false, usage)?;
            parts.targets.push(target);
        }
        let pixels = u64::from(input.width) * u64::from(input.height);
        // Where each target's texels start in the read-back buffer: 4 bytes a pixel for the
        // colour, 16 for a probe.
        let texel_bytes = |i: usize| if i == 0 { 4 } else { 16 };
        let offsets: Vec<u64> = (0..target_formats.len())
            .scan(0u64, |at, i| {
                let start = *at;
                *at += pixels * texel_bytes(i);
                Some(start)
            })
            .collect();
        let readback_size: u64 = (0..target_formats.len())
            .map(|i| pixels * texel_bytes(i))
            .sum();
        parts.depth = Some(Image::new(
            ctx,
            "depth target",
            DEPTH_FORMAT,
            extent,
            false,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?);
        parts.vertex_buffer = Some(Buffer::with_data(
            ctx,
            "vertices",
            as_bytes(input.vertices),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?);
        parts.index_buffer = Some(Buffer::with_data(
            ctx,
            "indices",
            as_bytes(input.indices),
            vk::BufferUsageFlags::INDEX_BUFFER,
        )?);
        parts.readback = Some(Buffer::new(
            ctx,
            "readback",
            readback_size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?);
        inject::step("renderer.queries")?;
        parts.timestamps = Some(TimestampPair::new(ctx)?);
        if ctx.info.pipeline_statistics {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::PIPELINE_STATISTICS)
                .query_count(1)
                .pipeline_statistics(vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS);
            let pool = unsafe { device.create_query_pool(&info, None) }
                .context("vkCreateQueryPool (statistics)")?;
            parts.statistics = Some(pool);
        }
        parts.finish(input, extent, set, offsets)
    }

    /// The same barrier on the colour target and every probe attachment.
    fn targets_barrier(
        &self,
        src: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
        dst: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
    ) -> Vec<vk::ImageMemoryBarrier2<'static>> {
        self.targets
            .iter()
            .map(|t| image_barrier(t.image, t.aspect, 1, src, dst))
            .collect()
    }

    /// Records one frame: clear, draw between timestamps (and the statistics query), and with
    /// `copy` the copies of every target into the read-back buffer.
    fn record(&self, ctx: &Context, cmd: vk::CommandBuffer, copy: bool) {
        let device = &ctx.device;

        self.timestamps.reset(ctx, cmd);
        if let Some(pool) = self.statistics {
            unsafe { device.cmd_reset_query_pool(cmd, pool, 0, 1) };
        }
        // The targets' old contents are discarded; clears are the first writes. The source
        // stage waits for the previous frame's copy or blit out of them (write-after-read,
        // when frames overlap in the viewer).
        let mut to_attachments = self.targets_barrier(
            (
                vk::PipelineStageFlags2::ALL_TRANSFER,
                vk::AccessFlags2::NONE,
                vk::ImageLayout::UNDEFINED,
            ),
            (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            ),
        );
        let to_depth = image_barrier(
            self.depth.image,
            self.depth.aspect,
            1,
            (
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
                vk::ImageLayout::UNDEFINED,
            ),
            (
                vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ
                    | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
                vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            ),
        );
        to_attachments.push(to_depth);
        pipeline_barrier(device, cmd, &[], &to_attachments);
        self.timestamps.write(ctx, cmd, 0);

        let [r, g, b, a] = self.clear;
        let color_attachments: Vec<_> = self
            .targets
            .iter()
            .enumerate()
            .map(|(i, t)| {
                // Probes clear to 0: a pixel no fragment reaches reads as zero everywhere.
                let clear = if i == 0 { [r, g, b, a] } else { [0.0; 4] };
                vk::RenderingAttachmentInfo::default()
                    .image_view(t.view)
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(vk::ClearValue {
                        color: vk::ClearColorValue { float32: clear },
                    })
            })
            .collect();
        let depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        let rendering = vk::RenderingInfo::default()
            .render_area(self.extent.into())
            .layer_count(1)
            .color_attachments(&color_attachments)
            .depth_attachment(&depth_attachment);
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            let viewport = vk::Viewport {
                x: 0.0,
                y: 0.0,
                width: self.width as f32,
                height: self.height as f32,
                min_depth: 0.0,
                max_depth: 1.0,
            };
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[self.extent.into()]);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.pipeline_layout,
                0,
                &[self.set],
                &[],
            );
            if uses_push_constants(self.technique) {
                let bytes = std::slice::from_raw_parts(
                    (&self.offset as *const OffsetState).cast::<u8>(),
                    std::mem::size_of::<OffsetState>(),
                );
                device.cmd_push_constants(
                    cmd,
                    self.pipeline_layout,
                    vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytes,
                );
            }
            device.cmd_bind_vertex_buffers(cmd, 0, &[self.vertex_buffer.buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, self.index_buffer.buffer, 0, vk::IndexType::UINT32);
            if let Some(pool) = self.statistics {
                device.cmd_begin_query(cmd, pool, 0, vk::QueryControlFlags::empty());
            }
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
            if let Some(pool) = self.statistics {
                device.cmd_end_query(cmd, pool, 0);
            }
            device.cmd_end_rendering(cmd);
        }
        self.timestamps.write(ctx, cmd, 1);

        if !copy {
            return;
        }
        // Colour attachment writes -> copy reads (read-after-write on every target).
        let to_copy = self.targets_barrier(
            (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            ),
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_READ,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            ),
        );
        pipeline_barrier(device, cmd, &[], &to_copy);
        for (t, &offset) in self.targets.iter().zip(&self.offsets) {
            let region = vk::BufferImageCopy::default()
                .buffer_offset(offset)
                .image_subresource(
                    vk::ImageSubresourceLayers::default()
                        .aspect_mask(vk::ImageAspectFlags::COLOR)
                        .layer_count(1),
                )
                .image_extent(vk::Extent3D {
                    width: self.width,
                    height: self.height,
                    depth: 1,
                });
            unsafe {
                device.cmd_copy_image_to_buffer(
                    cmd,
                    t.image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    self.readback.buffer,
                    &[region],
                )
            };
        }
        // Copy writes -> host reads: the host may read the buffer only after this (Vulkan
        // "Host Write Ordering Guarantees" covers the other direction only).
        let to_host = memory_barrier(
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
        );
        pipeline_barrier(device, cmd, &[to_host], &[]);
    }

    /// Records a frame into the caller's command buffer (the viewer's): afterwards the colour
    /// target is in COLOR_ATTACHMENT_OPTIMAL, written at COLOR_ATTACHMENT_OUTPUT.
    pub fn record_into(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        self.record(ctx, cmd, false);
    }

    /// The colour target (0) or a probe attachment (1..=4) and its format.
    pub fn target(&self, index: usize) -> Option<(vk::Image, vk::Format)> {
        self.targets.get(index).map(|t| (t.image, t.format))
    }

    /// GPU time of the last frame recorded, once it has completed.
    pub fn last_gpu_ms(&self, ctx: &Context) -> Result<f64> {
        self.timestamps.elapsed_ms(ctx)
    }

    /// Draws one frame and measures it: GPU time from the timestamps, CPU time around submit
    /// and wait, and fragment-shader invocations where the device counts them.
    pub fn frame(&self, ctx: &Context) -> Result<FrameTiming> {
        let start = std::time::Instant::now();
        ctx.one_time_submit(|cmd| self.record(ctx, cmd, false))?;
        let cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        let fragment_invocations = match self.statistics {
            Some(pool) => {
                let mut count = [0u64; 1];
                unsafe {
                    ctx.device.get_query_pool_results(
                        pool,
                        0,
                        &mut count,
                        vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
                    )
                }
                .context("vkGetQueryPoolResults (statistics)")?;
                Some(count[0])
            }
            None => None,
        };
        Ok(FrameTiming {
            gpu_ms: self.timestamps.elapsed_ms(ctx)?,
            cpu_ms,
            fragment_invocations,
        })
    }

    /// Draws one frame and reads every target back.
    pub fn read_back(&self, ctx: &Context) -> Result<Frame> {
        ctx.one_time_submit(|cmd| self.record(ctx, cmd, true))?;
        let pixels = u64::from(self.width) * u64::from(self.height);
        let readback = &self.readback;
        let offsets = &self.offsets;
        let bytes = readback.mapped()?;
        let colour_len = (pixels * 4) as usize;
        let probes = self.probes.then(|| {
            std::array::from_fn(|k| {
                let start = offsets[k + 1] as usize;
                bytes[start..start + (pixels * 16) as usize]
                    .chunks_exact(16)
                    .map(|t| {
                        std::array::from_fn(|c| {
                            f32::from_ne_bytes(t[4 * c..4 * c + 4].try_into().expect("4 bytes"))
                        })
                    })
                    .collect()
            })
        });
        Ok(Frame {
            width: self.width,
            height: self.height,
            rgba: bytes[..colour_len].to_vec(),
            probes,
            gpu_ms: self.timestamps.elapsed_ms(ctx)?,
        })
    }

    /// Destroys every object, in reverse creation order.
    pub fn destroy(self, ctx: &Context) {
        drop(Parts::from_renderer(ctx, self));
    }
}
