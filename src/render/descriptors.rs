//! The resources the programs read besides their textures' images: the GPU set-up's uniform
//! block and vertex probe, and the one descriptor set that binds them with the textures.

use anyhow::{Context as _, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;

use super::interface::*;
use super::parts::Parts;
use super::{DrawInput, SetupBuffers, SETUP_REGIONS};
use crate::vk::inject;
use crate::vk::memory::Buffer;
use crate::vk::Context;
use model::{SetupBlock, VERTEX_PROBE_VECS};

/// The GPU set-up's uniform block, `SETUP_REGIONS` copies each at an offset the device allows
/// for a dynamic uniform buffer (minUniformBufferOffsetAlignment), and a probe renderer's
/// vertex probe: 5 vec4 a vertex, read by the host after the draw.
pub(super) fn create_setup_buffers(
    parts: &mut Parts,
    ctx: &Context,
    input: &DrawInput,
) -> Result<()> {
    let Some(setup) = &input.setup else {
        return Ok(());
    };
    let size = std::mem::size_of::<SetupBlock>() as u64;
    let align = ctx.info.min_uniform_offset_alignment.max(1);
    let stride = size.div_ceil(align) * align;
    let mut bytes = vec![0u8; (stride * u64::from(SETUP_REGIONS)) as usize];
    for region in bytes.chunks_mut(stride as usize) {
        region[..size as usize].copy_from_slice(bytemuck::bytes_of(&setup.block));
    }
    let uniform = Buffer::with_data(
        ctx,
        "set-up block",
        &bytes,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    )?;
    let buffers = parts.setup.insert(SetupBuffers {
        uniform,
        stride,
        probe: None,
    });
    if setup.probe {
        let bytes = setup.vertices.len().max(1) * VERTEX_PROBE_VECS * 16;
        buffers.probe = Some(Buffer::new(
            ctx,
            "vertex probe",
            bytes as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::GpuToCpu,
        )?);
    }
    Ok(())
}

/// The set's bindings: the program's textures, read in the fragment stage, then the GPU
/// set-up's block (at a dynamic offset) and vertex probe, in the vertex stage.
fn set_bindings(input: &DrawInput) -> Vec<(u32, vk::DescriptorType, vk::ShaderStageFlags)> {
    let mut bindings: Vec<_> = input
        .textures
        .iter()
        .map(|b| {
            (
                b.binding,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::FRAGMENT,
            )
        })
        .collect();
    if let Some(setup) = &input.setup {
        let vertex = vk::ShaderStageFlags::VERTEX;
        bindings.push((
            BINDING_SETUP,
            vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
            vertex,
        ));
        if setup.probe {
            bindings.push((
                BINDING_VERTEX_PROBE,
                vk::DescriptorType::STORAGE_BUFFER,
                vertex,
            ));
        }
    }
    bindings
}

/// One set with the program's textures and the GPU set-up's buffers.
pub(super) fn create_descriptors(
    parts: &mut Parts,
    ctx: &Context,
    input: &DrawInput,
) -> Result<vk::DescriptorSet> {
    let device = &ctx.device;
    let wanted = set_bindings(input);
    let set_layout = {
        let bindings: Vec<_> = wanted
            .iter()
            .map(|&(binding, ty, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(ty)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        inject::step("renderer.set-layout")?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        unsafe { device.create_descriptor_set_layout(&info, None) }
            .context("vkCreateDescriptorSetLayout")?
    };
    parts.set_layout = set_layout;
    let descriptor_pool = {
        let sizes: Vec<_> = wanted
            .iter()
            .map(|&(_, ty, _)| vk::DescriptorPoolSize::default().ty(ty).descriptor_count(1))
            .collect();
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        inject::step("renderer.descriptor-pool")?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        unsafe { device.create_descriptor_pool(&info, None) }.context("vkCreateDescriptorPool")?
    };
    parts.descriptor_pool = descriptor_pool;
    let set = {
        let layouts = [parts.set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(descriptor_pool)
            .set_layouts(&layouts);
        // Freed with its pool.
        inject::step("renderer.descriptor-set")?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        unsafe { device.allocate_descriptor_sets(&info) }.context("vkAllocateDescriptorSets")?[0]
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
        // SAFETY: the set is in no pending command buffer; the views and samplers are alive.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
    }
    if let Some(setup) = &parts.setup {
        write_setup_descriptors(device, set, setup);
    }
    Ok(set)
}

/// The set-up block (one region's range; the dynamic offset picks the region) and the vertex
/// probe.
fn write_setup_descriptors(device: &ash::Device, set: vk::DescriptorSet, setup: &SetupBuffers) {
    let block = [vk::DescriptorBufferInfo::default()
        .buffer(setup.uniform.buffer)
        .range(std::mem::size_of::<SetupBlock>() as u64)];
    let mut writes = vec![vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(BINDING_SETUP)
        .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
        .buffer_info(&block)];
    let probe = setup.probe.as_ref().map(|p| {
        [vk::DescriptorBufferInfo::default()
            .buffer(p.buffer)
            .range(vk::WHOLE_SIZE)]
    });
    if let Some(info) = &probe {
        writes.push(
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(BINDING_VERTEX_PROBE)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(info),
        );
    }
    // SAFETY: the set is in no pending command buffer; the buffers are alive.
    unsafe { device.update_descriptor_sets(&writes, &[]) };
}
