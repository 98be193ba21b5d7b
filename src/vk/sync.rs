//! synchronization2 barrier helpers. Each call site spells out both halves of the dependency:
//! source stage/access/layout -> destination stage/access/layout, and names the hazard.

use ash::vk;

/// One image barrier over `layers` array layers of the colour or depth aspect, every mip level
/// (a sampled texture's chain moves between layouts whole).
#[allow(clippy::too_many_arguments)]
pub fn image_barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    layers: u32,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .old_layout(src.2)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .new_layout(dst.2)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(
            vk::ImageSubresourceRange::default()
                .aspect_mask(aspect)
                .level_count(vk::REMAINING_MIP_LEVELS)
                .layer_count(layers),
        )
}

/// A global memory barrier (no layout), e.g. transfer writes -> host reads before read-back.
pub fn memory_barrier(
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
) -> vk::MemoryBarrier2<'static> {
    vk::MemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
}

/// Records `vkCmdPipelineBarrier2` with the given barriers.
pub fn pipeline_barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    memory: &[vk::MemoryBarrier2<'_>],
    images: &[vk::ImageMemoryBarrier2<'_>],
) {
    let dependency = vk::DependencyInfo::default()
        .memory_barriers(memory)
        .image_memory_barriers(images);
    // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
    unsafe { device.cmd_pipeline_barrier2(cmd, &dependency) };
}

/// Copy writes -> host reads: the host may read a buffer a copy wrote only after this (Vulkan
/// "Host Write Ordering Guarantees" covers the other direction only). Every read-back ends so.
pub fn copy_to_host_barrier(device: &ash::Device, cmd: vk::CommandBuffer) {
    let to_host = memory_barrier(
        (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_WRITE,
        ),
        (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
    );
    pipeline_barrier(device, cmd, &[to_host], &[]);
}
