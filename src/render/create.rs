//! `Renderer::new`: every object of a draw, in creation order, each handed to `Parts` the
//! moment it exists, so that a failed step destroys what came before it.

use anyhow::{Context as _, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;

use super::descriptors::{create_descriptors, create_setup_buffers};
use super::interface::*;
use super::parts::Parts;
use super::program::{fragment_program, uses_push_constants, vertex_program};
use super::{DrawInput, OffsetState, Renderer, TextureRef};
use crate::vk::inject;
use crate::vk::memory::{create_sampler, Buffer, Image};
use crate::vk::shaders;
use crate::vk::timing::TimestampPair;
use crate::vk::Context;
use model::texture::TexelFormat;
use model::{Filter, MipMode};
use model::{ObjectVertex, Vertex};

impl Renderer {
    /// Creates every object of a draw, in order: textures, descriptors, the pipeline, the
    /// targets, the vertex data, the read-back buffer and the queries. Each goes into `parts`
    /// as it is made, so a failed step destroys the ones before it (`Parts`'s `Drop`).
    pub fn new(ctx: &Context, input: &DrawInput) -> Result<Self> {
        let extent = vk::Extent2D {
            width: input.width,
            height: input.height,
        };
        let mut parts = Parts::new(ctx);
        create_textures(&mut parts, ctx, input)?;
        create_setup_buffers(&mut parts, ctx, input)?;
        let set = create_descriptors(&mut parts, ctx, input)?;
        create_pipeline_layout(&mut parts, ctx, input)?;
        let formats = target_formats(input);
        create_pipeline(&mut parts, ctx, input, &formats)?;
        let offsets = create_targets_and_buffers(&mut parts, ctx, input, &formats, extent)?;
        parts.finish(input, extent, set, offsets)
    }
}

fn create_textures(parts: &mut Parts, ctx: &Context, input: &DrawInput) -> Result<()> {
    // The stages' textures, each with its own sampler (filter and address mode); a cube's six
    // layers go in Vulkan order +X -X +Y -Y +Z -Z.
    for bound in &input.textures {
        // Per level, one byte slice per layer, and the base level's format and extent.
        let (what, format, side, levels): (_, _, _, Vec<Vec<&[u8]>>) = match bound.texture {
            TextureRef::D2(levels) => (
                "2D",
                vk_format(levels[0].format),
                (levels[0].width, levels[0].height),
                levels.iter().map(|t| vec![t.bytes.as_slice()]).collect(),
            ),
            TextureRef::Cube(levels) => (
                "cube",
                vk::Format::R8G8B8A8_UNORM,
                (levels[0].size, levels[0].size),
                levels
                    .iter()
                    .map(|c| c.faces.iter().map(Vec::as_slice).collect())
                    .collect(),
            ),
        };
        let image = Image::sampled_with_data(
            ctx,
            &format!("binding {} {what}", bound.binding),
            format,
            vk::Extent2D {
                width: side.0,
                height: side.1,
            },
            &levels,
        )?;
        parts.images.push(image);
        let filter = match bound.filter.texel() {
            Filter::Linear => vk::Filter::LINEAR,
            Filter::Nearest => vk::Filter::NEAREST,
        };
        let mip = match bound.filter.mip_on(levels.len()) {
            MipMode::Linear => vk::SamplerMipmapMode::LINEAR,
            MipMode::Nearest => vk::SamplerMipmapMode::NEAREST,
        };
        inject::step("renderer.sampler")?;
        parts.samplers.push(create_sampler(
            ctx,
            filter,
            mip,
            levels.len() as u32,
            bound.address,
            bound.border,
        )?);
    }

    Ok(())
}

/// The Vulkan format that holds a model texture's texels byte for byte.
fn vk_format(format: TexelFormat) -> vk::Format {
    match format {
        TexelFormat::Rgba8Unorm => vk::Format::R8G8B8A8_UNORM,
        TexelFormat::Rg16Snorm => vk::Format::R16G16_SNORM,
        TexelFormat::Rg8Snorm => vk::Format::R8G8_SNORM,
        TexelFormat::R8Unorm => vk::Format::R8_UNORM,
        TexelFormat::Rgba8Snorm => vk::Format::R8G8B8A8_SNORM,
        TexelFormat::Rgba16Sfloat => vk::Format::R16G16B16A16_SFLOAT,
    }
}

fn create_pipeline_layout(parts: &mut Parts, ctx: &Context, input: &DrawInput) -> Result<()> {
    let device = &ctx.device;
    let pipeline_layout = {
        let layouts = [parts.set_layout];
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
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        unsafe { device.create_pipeline_layout(&info, None) }.context("vkCreatePipelineLayout")?
    };
    parts.pipeline_layout = pipeline_layout;
    Ok(())
}

/// The colour target, then the probe attachments in the program's output locations.
fn target_formats(input: &DrawInput) -> Vec<vk::Format> {
    std::iter::once(COLOR_FORMAT)
        .chain(std::iter::repeat_n(
            PROBE_FORMAT,
            if input.probes { PROBE_COUNT } else { 0 },
        ))
        .collect()
}

/// The technique's fragment program, specialised by its constants, with the vertex program.
/// The shader modules live only while the pipeline is created.
fn create_pipeline(
    parts: &mut Parts,
    ctx: &Context,
    input: &DrawInput,
    target_formats: &[vk::Format],
) -> Result<()> {
    let device = &ctx.device;
    let (frag_name, frag_spirv, constants) = fragment_program(input);
    let (vert_name, vert_spirv, vert_constants) = vertex_program(input);
    inject::step("renderer.vertex-module")?;
    let vert = shaders::create_module(ctx, vert_name, vert_spirv)?;
    // The module's name as build.rs wrote it, so REFLECTBUMP_SPIRV_DIR can replace it.
    let module_name = if input.probes && input.pass.is_none() {
        format!("{frag_name}.probes")
    } else {
        frag_name.to_string()
    };
    let frag = inject::step("renderer.fragment-module")
        .and_then(|()| shaders::create_module(ctx, &module_name, frag_spirv))
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        .inspect_err(|_| unsafe { device.destroy_shader_module(vert, None) })?;
    let modules = (vert, frag);
    let created = inject::step("renderer.pipeline").map(|()| {
        graphics_pipeline(
            device,
            input,
            parts.pipeline_layout,
            target_formats,
            modules,
            (&vert_constants, &constants),
        )
    });
    // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
    unsafe {
        device.destroy_shader_module(vert, None);
        device.destroy_shader_module(frag, None);
    }
    parts.pipeline = created?.context("vkCreateGraphicsPipelines")?;
    Ok(())
}

// The GPU set-up's vertices share the layout: five vec4 at the same offsets.
const _: () = assert!(std::mem::size_of::<ObjectVertex>() == std::mem::size_of::<Vertex>());

/// The one vertex buffer binding and its five attributes, at `Vertex`'s field offsets: the
/// clip-space position and the four (s, t, r, q) sets (glsl/texture_shader.vert), or an
/// `ObjectVertex`'s five vectors (glsl/setup.vert).
fn vertex_layout() -> (
    [vk::VertexInputBindingDescription; 1],
    Vec<vk::VertexInputAttributeDescription>,
) {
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
    (vertex_bindings, vertex_attributes)
}

/// A specialization constant: its id and its 32-bit value.
type SpecConstant = (u32, i32);

/// 32-bit specialization constants packed one after another.
fn specialization(constants: &[SpecConstant]) -> (Vec<vk::SpecializationMapEntry>, Vec<u8>) {
    let entries = constants
        .iter()
        .enumerate()
        .map(|(i, &(id, _))| {
            vk::SpecializationMapEntry::default()
                .constant_id(id)
                .offset(4 * i as u32)
                .size(4)
        })
        .collect();
    let data = constants
        .iter()
        .flat_map(|&(_, v)| v.to_ne_bytes())
        .collect();
    (entries, data)
}

/// The pipeline's state, declared: vertex layout of `Vertex`, triangle lists, dynamic viewport
/// and scissor, back-face culling where the scene closes, depth test, no blending, and dynamic
/// rendering into `target_formats` and the depth format.
fn graphics_pipeline(
    device: &ash::Device,
    input: &DrawInput,
    layout: vk::PipelineLayout,
    target_formats: &[vk::Format],
    (vert, frag): (vk::ShaderModule, vk::ShaderModule),
    (vert_constants, constants): (&[SpecConstant], &[SpecConstant]),
) -> Result<vk::Pipeline, vk::Result> {
    let (vert_entries, vert_data) = specialization(vert_constants);
    let vert_spec = vk::SpecializationInfo::default()
        .map_entries(&vert_entries)
        .data(&vert_data);
    let (spec_entries, spec_data) = specialization(constants);
    let spec = vk::SpecializationInfo::default()
        .map_entries(&spec_entries)
        .data(&spec_data);
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(c"main")
            .specialization_info(&vert_spec),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag)
            .name(c"main")
            .specialization_info(&spec),
    ];
    let (vertex_bindings, vertex_attributes) = vertex_layout();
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
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(target_formats)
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
        .layout(layout)
        .push_next(&mut rendering);
    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
    let pipelines =
        unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
    pipelines.map(|p| p[0]).map_err(|(_, e)| e)
}

/// The targets, the depth buffer, the vertex and index data, the read-back buffer and the
/// queries; returns where each target starts in the read-back buffer.
fn create_targets_and_buffers(
    parts: &mut Parts,
    ctx: &Context,
    input: &DrawInput,
    target_formats: &[vk::Format],
    extent: vk::Extent2D,
) -> Result<Vec<u64>> {
    let device = &ctx.device;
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
    let vertex_bytes: &[u8] = match &input.setup {
        Some(setup) => bytemuck::cast_slice(setup.vertices),
        None => bytemuck::cast_slice(input.vertices),
    };
    parts.vertex_buffer = Some(Buffer::with_data(
        ctx,
        "vertices",
        vertex_bytes,
        vk::BufferUsageFlags::VERTEX_BUFFER,
    )?);
    parts.index_buffer = Some(Buffer::with_data(
        ctx,
        "indices",
        bytemuck::cast_slice(input.indices),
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
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let pool = unsafe { device.create_query_pool(&info, None) }
            .context("vkCreateQueryPool (statistics)")?;
        parts.statistics = Some(pool);
    }
    Ok(offsets)
}
