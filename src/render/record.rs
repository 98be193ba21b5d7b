//! Recording one frame: barriers, the draw between timestamps, the copies into the read-back
//! buffer.

use ash::vk;

use super::program::uses_push_constants;
use super::{Probe, Renderer, Slot};
use crate::vk::memory::layer_copy;
use crate::vk::sync::{copy_to_host_barrier, image_barrier, memory_barrier, pipeline_barrier};
use crate::vk::Context;

/// Which targets a recorded frame copies into the read-back buffer: none (a timed frame),
/// all, or one probe's.
#[derive(Clone, Copy)]
pub(super) enum Copies {
    None,
    All,
    Probe(Probe),
}

/// The index of `probe`'s attachment in `Renderer::targets` and `offsets`: target 0 is the
/// colour, probe k is target k + 1.
pub(super) fn probe_target(probe: Probe) -> usize {
    probe.index() + 1
}

impl Renderer {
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

    /// Records one frame: clear, draw between timestamps (and the statistics query), and the
    /// copies `copy` asks for into the read-back buffer.
    pub(super) fn record(&self, ctx: &Context, cmd: vk::CommandBuffer, copy: Copies) {
        let own = Slot {
            vertices: self.vertex_buffer.buffer,
            timestamps: &self.timestamps,
            setup_region: 0,
        };
        self.record_frame(ctx, cmd, &own, self.statistics);
        match copy {
            Copies::None => {}
            Copies::All => self.record_copies(ctx, cmd, None),
            Copies::Probe(p) => self.record_copies(ctx, cmd, Some(probe_target(p))),
        }
    }

    /// Transitions, then the draw between the slot's timestamps.
    fn record_frame(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        slot: &Slot,
        statistics: Option<vk::QueryPool>,
    ) {
        self.record_transitions(ctx, cmd, slot, statistics);
        slot.timestamps.write(ctx, cmd, 0);
        self.record_draw(ctx, cmd, slot, statistics);
        slot.timestamps.write(ctx, cmd, 1);
    }

    /// Resets the queries and moves every target and the depth buffer into its attachment
    /// layout.
    fn record_transitions(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        slot: &Slot,
        statistics: Option<vk::QueryPool>,
    ) {
        let device = &ctx.device;
        slot.timestamps.reset(ctx, cmd);
        if let Some(pool) = statistics {
            // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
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
            // The previous frame's depth writes (write-after-write when the viewer's frames
            // overlap); its contents are discarded (Vulkan "Image Layout Transitions").
            (
                vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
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
    }

    /// Every target cleared and stored (probes clear to 0, so a pixel no fragment reaches
    /// reads as zero everywhere), and the depth buffer cleared to 1 and not kept.
    fn attachments(
        &self,
    ) -> (
        Vec<vk::RenderingAttachmentInfo<'_>>,
        vk::RenderingAttachmentInfo<'_>,
    ) {
        let [r, g, b, a] = self.clear;
        let color_attachments: Vec<_> = self
            .targets
            .iter()
            .enumerate()
            .map(|(i, t)| {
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
        (color_attachments, depth_attachment)
    }

    /// The draw: dynamic rendering that clears every attachment, the pipeline, its set and
    /// push constants, the mesh (inside the statistics query).
    fn record_draw(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        slot: &Slot,
        statistics: Option<vk::QueryPool>,
    ) {
        let device = &ctx.device;
        let (color_attachments, depth_attachment) = self.attachments();
        // The GPU set-up's block is bound at the slot's region.
        let dynamic_offset = self
            .setup
            .as_ref()
            .map(|s| (u64::from(slot.setup_region) * s.stride) as u32);
        let rendering = vk::RenderingInfo::default()
            .render_area(self.extent.into())
            .layer_count(1)
            .color_attachments(&color_attachments)
            .depth_attachment(&depth_attachment);
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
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
                dynamic_offset.as_slice(),
            );
            if uses_push_constants(self.technique) {
                device.cmd_push_constants(
                    cmd,
                    self.pipeline_layout,
                    vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::bytes_of(&self.offset),
                );
            }
            device.cmd_bind_vertex_buffers(cmd, 0, &[slot.vertices], &[0]);
            device.cmd_bind_index_buffer(cmd, self.index_buffer.buffer, 0, vk::IndexType::UINT32);
            if let Some(pool) = statistics {
                device.cmd_begin_query(cmd, pool, 0, vk::QueryControlFlags::empty());
            }
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
            if let Some(pool) = statistics {
                device.cmd_end_query(cmd, pool, 0);
            }
            device.cmd_end_rendering(cmd);
        }
    }

    /// Every target (or only target `only`) copied into the read-back buffer at its offset,
    /// then made visible to the host. Every target, copied or not, goes to
    /// TRANSFER_SRC_OPTIMAL; the next frame's transitions start from UNDEFINED, discarding it.
    fn record_copies(&self, ctx: &Context, cmd: vk::CommandBuffer, only: Option<usize>) {
        let device = &ctx.device;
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
        for (k, (t, &offset)) in self.targets.iter().zip(&self.offsets).enumerate() {
            if only.is_some_and(|o| o != k) {
                continue;
            }
            let region = layer_copy(offset, 0, self.extent);
            // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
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
        copy_to_host_barrier(device, cmd);
        if self.setup.as_ref().is_some_and(|s| s.probe.is_some()) {
            // The vertex probe's stores -> host reads (read-after-write).
            let to_host = memory_barrier(
                (
                    vk::PipelineStageFlags2::VERTEX_SHADER,
                    vk::AccessFlags2::SHADER_STORAGE_WRITE,
                ),
                (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
            );
            pipeline_barrier(device, cmd, &[to_host], &[]);
        }
    }

    /// Records a frame into the caller's command buffer (the viewer's), drawing the slot's
    /// vertices between the slot's timestamps, so that frames in flight share no per-frame
    /// data; afterwards the colour target is in COLOR_ATTACHMENT_OPTIMAL, written at
    /// COLOR_ATTACHMENT_OUTPUT. The statistics query stays out: one pool cannot serve frames
    /// in flight.
    pub fn record_into(&self, ctx: &Context, cmd: vk::CommandBuffer, slot: &Slot) {
        self.record_frame(ctx, cmd, slot, None);
    }
}
