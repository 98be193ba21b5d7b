//! The headless GPU path: upload the stage textures, build the pipeline for the scene's
//! program, draw once into an offscreen RGBA8 target with dynamic rendering, read it back.
//! Every Vulkan object this needs is created and destroyed in `draw`, top to bottom.

use anyhow::{Context as _, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::model::Filter;
use crate::scene::Vertex;
use crate::texture::{CubeMap, NormalFormat, Texture2d};
use crate::vk::memory::{create_sampler, Buffer, Image};
use crate::vk::shaders;
use crate::vk::sync::{image_barrier, memory_barrier, pipeline_barrier};
use crate::vk::timing::TimestampPair;
use crate::vk::Context;

// Mirrors glsl/include/bindings.glsl; tests/unit.rs checks that they agree.
pub const BINDING_STAGE0_TEXTURE: u32 = 0;
pub const BINDING_ENV_CUBE: u32 = 1;
pub const LOCATION_POSITION: u32 = 0;
pub const LOCATION_TEXCOORD0: u32 = 1;
pub const SPEC_NORMAL_FORMAT: u32 = 0;
pub const NORMAL_FORMAT_RGB8_EXPAND: i32 = 0;
pub const NORMAL_FORMAT_SIGNED_HILO16: i32 = 1;

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Everything one draw needs; plain data, no Vulkan handles.
pub struct DrawInput<'a> {
    pub width: u32,
    pub height: u32,
    pub vertices: &'a [Vertex],
    pub indices: &'a [u32],
    pub stage0: &'a Texture2d,
    pub cube: &'a CubeMap,
    pub normal_format: NormalFormat,
    pub filter: Filter,
    pub clear: [f32; 4],
}

pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    pub gpu_ms: f64,
}

fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: T is a #[repr(C)] plain-old-data type (Vertex or u32) without padding bytes.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
}

pub fn draw(ctx: &Context, input: &DrawInput) -> Result<Frame> {
    let device = &ctx.device;
    let extent = vk::Extent2D {
        width: input.width,
        height: input.height,
    };

    // Textures of stages 0 and 3; the cube's six layers go in Vulkan order +X -X +Y -Y +Z -Z.
    let stage0 = Image::sampled_with_data(
        ctx,
        "stage0 normal map",
        input.stage0.format.vk_format(),
        vk::Extent2D {
            width: input.stage0.width,
            height: input.stage0.height,
        },
        &[&input.stage0.bytes],
    )?;
    let faces: Vec<&[u8]> = input.cube.faces.iter().map(Vec::as_slice).collect();
    let cube = Image::sampled_with_data(
        ctx,
        "stage3 environment cube",
        vk::Format::R8G8B8A8_UNORM,
        vk::Extent2D {
            width: input.cube.size,
            height: input.cube.size,
        },
        &faces,
    )?;
    let sampler = create_sampler(
        ctx,
        match input.filter {
            Filter::Linear => vk::Filter::LINEAR,
            Filter::Nearest => vk::Filter::NEAREST,
        },
    )?;

    // One set: the stage-0 texture and the cube, both read in the fragment stage.
    let set_layout = {
        let bindings = [BINDING_STAGE0_TEXTURE, BINDING_ENV_CUBE].map(|binding| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT)
        });
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        unsafe { device.create_descriptor_set_layout(&info, None) }
            .context("vkCreateDescriptorSetLayout")?
    };
    let descriptor_pool = {
        let sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
            .descriptor_count(2)];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        unsafe { device.create_descriptor_pool(&info, None) }.context("vkCreateDescriptorPool")?
    };
    let set = {
        let layouts = [set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(descriptor_pool)
            .set_layouts(&layouts);
        unsafe { device.allocate_descriptor_sets(&info) }.context("vkAllocateDescriptorSets")?[0]
    };
    {
        let image_info = |view| {
            [vk::DescriptorImageInfo::default()
                .sampler(sampler)
                .image_view(view)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
        };
        let (stage0_info, cube_info) = (image_info(stage0.view), image_info(cube.view));
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(BINDING_STAGE0_TEXTURE)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&stage0_info),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(BINDING_ENV_CUBE)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&cube_info),
        ];
        unsafe { device.update_descriptor_sets(&writes, &[]) };
    }

    let pipeline_layout = {
        let layouts = [set_layout];
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&layouts);
        unsafe { device.create_pipeline_layout(&info, None) }.context("vkCreatePipelineLayout")?
    };

    // The program's GLSL, specialised to the normal format (the one switch the program has).
    let pipeline = {
        let vert =
            shaders::create_module(ctx, "texture_shader.vert", shaders::TEXTURE_SHADER_VERT)?;
        let frag = shaders::create_module(ctx, "reflect.frag", shaders::REFLECT_FRAG)?;
        let format_value: i32 = match input.normal_format {
            NormalFormat::Rgb8 => NORMAL_FORMAT_RGB8_EXPAND,
            NormalFormat::Hilo16 => NORMAL_FORMAT_SIGNED_HILO16,
        };
        let spec_entries = [vk::SpecializationMapEntry::default()
            .constant_id(SPEC_NORMAL_FORMAT)
            .offset(0)
            .size(4)];
        let spec_data = format_value.to_ne_bytes();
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
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::BACK)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(vk::CompareOp::LESS);
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let color_formats = [COLOR_FORMAT];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&color_formats)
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
        let created =
            unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
        // The modules are only needed while the pipeline is created.
        unsafe {
            device.destroy_shader_module(vert, None);
            device.destroy_shader_module(frag, None);
        }
        created
            .map_err(|(_, e)| e)
            .context("vkCreateGraphicsPipelines")?[0]
    };

    let color = Image::new(
        ctx,
        "colour target",
        COLOR_FORMAT,
        extent,
        false,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
    )?;
    let depth = Image::new(
        ctx,
        "depth target",
        DEPTH_FORMAT,
        extent,
        false,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
    )?;
    let vertex_buffer = Buffer::with_data(
        ctx,
        "vertices",
        as_bytes(input.vertices),
        vk::BufferUsageFlags::VERTEX_BUFFER,
    )?;
    let index_buffer = Buffer::with_data(
        ctx,
        "indices",
        as_bytes(input.indices),
        vk::BufferUsageFlags::INDEX_BUFFER,
    )?;
    let readback = Buffer::new(
        ctx,
        "readback",
        u64::from(input.width) * u64::from(input.height) * 4,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;
    let timestamps = TimestampPair::new(ctx)?;

    let submitted = ctx.one_time_submit(|cmd| {
        timestamps.reset(ctx, cmd);
        // The targets' old contents are discarded; clears are the first writes.
        let to_color = image_barrier(
            color.image,
            color.aspect,
            1,
            (
                vk::PipelineStageFlags2::NONE,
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
            depth.image,
            depth.aspect,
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
        pipeline_barrier(device, cmd, &[], &[to_color, to_depth]);
        timestamps.write(ctx, cmd, 0);

        let [r, g, b, a] = input.clear;
        let color_attachments = [vk::RenderingAttachmentInfo::default()
            .image_view(color.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: [r, g, b, a],
                },
            })];
        let depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(depth.view)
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
            .render_area(extent.into())
            .layer_count(1)
            .color_attachments(&color_attachments)
            .depth_attachment(&depth_attachment);
        unsafe {
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            let viewport = vk::Viewport {
                x: 0.0,
                y: 0.0,
                width: input.width as f32,
                height: input.height as f32,
                min_depth: 0.0,
                max_depth: 1.0,
            };
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[extent.into()]);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline_layout,
                0,
                &[set],
                &[],
            );
            device.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer.buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, index_buffer.buffer, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, input.indices.len() as u32, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        timestamps.write(ctx, cmd, 1);

        // Colour attachment writes -> copy reads (read-after-write on the target).
        let to_copy = image_barrier(
            color.image,
            color.aspect,
            1,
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
        pipeline_barrier(device, cmd, &[], &[to_copy]);
        let region = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: input.width,
                height: input.height,
                depth: 1,
            });
        unsafe {
            device.cmd_copy_image_to_buffer(
                cmd,
                color.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readback.buffer,
                &[region],
            )
        };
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
    });
    let frame = submitted.and_then(|()| {
        Ok(Frame {
            width: input.width,
            height: input.height,
            rgba: readback.mapped()?.to_vec(),
            gpu_ms: timestamps.elapsed_ms(ctx)?,
        })
    });

    timestamps.destroy(ctx);
    readback.destroy(ctx);
    index_buffer.destroy(ctx);
    vertex_buffer.destroy(ctx);
    depth.destroy(ctx);
    color.destroy(ctx);
    unsafe {
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(pipeline_layout, None);
        device.destroy_descriptor_pool(descriptor_pool, None);
        device.destroy_descriptor_set_layout(set_layout, None);
        device.destroy_sampler(sampler, None);
    }
    cube.destroy(ctx);
    stage0.destroy(ctx);
    frame
}
