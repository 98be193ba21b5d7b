//! One frame of the viewer: wait for the slot, acquire an image, record the renderer's frame
//! and the blit into the swapchain image (and a screenshot copy), submit, present.

use anyhow::{Context as _, Result};
use ash::vk;

use super::gpu::Gpu;
use super::FRAMES_IN_FLIGHT;
use crate::render::Slot;
use crate::vk::memory::{layer_copy, Buffer};
use crate::vk::sync::{copy_to_host_barrier, image_barrier, pipeline_barrier};

/// An image barrier's source or destination: stage, access, layout.
type Scope = (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout);

const COLOUR: vk::ImageAspectFlags = vk::ImageAspectFlags::COLOR;

impl Gpu {
    /// Draws a frame into the next swapchain image and presents it; with `shot`, also copies
    /// that image into a buffer and returns it as RGBA8.
    pub(super) fn draw(
        &mut self,
        probe: Option<usize>,
        present_mode: vk::PresentModeKHR,
        shot: bool,
    ) -> Result<Option<(u32, u32, Vec<u8>)>> {
        if self.swapchain.is_none() || self.renderer.is_none() {
            return Ok(None);
        }
        let Some(index) = self.acquire(present_mode, probe)? else {
            return Ok(None);
        };
        if shot {
            self.ensure_screenshot_buffer()?;
        }
        self.record(index, probe, shot)?;
        let presented = self.submit_and_present(index)?;
        let slot = self.frame;
        self.frame = (self.frame + 1) % FRAMES_IN_FLIGHT;
        let out = if shot {
            Some(self.read_screenshot(slot)?)
        } else {
            None
        };
        self.show_gpu_time();
        match presented {
            Ok(false) => {}
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate(present_mode, probe)?
            }
            Err(e) => return Err(anyhow::Error::new(e).context("vkQueuePresentKHR")),
        }
        Ok(out)
    }

    /// Waits for this slot's previous frame, then acquires a swapchain image; `None` when the
    /// swapchain was out of date and has been recreated.
    fn acquire(
        &mut self,
        present_mode: vk::PresentModeKHR,
        probe: Option<usize>,
    ) -> Result<Option<u32>> {
        self.finish_slot()?;
        let sc = self.swapchain.as_ref().context("swapchain")?;
        let device = &self.ctx.device;
        let f = &self.frames[self.frame];
        // SAFETY: the swapchain and this slot's semaphore are alive, and the semaphore is
        // unsignalled: its last wait was in this slot's previous submission, which the fence
        // above has seen complete.
        let acquired = unsafe {
            sc.loader
                .acquire_next_image(sc.swapchain, u64::MAX, f.acquired, vk::Fence::null())
        };
        let index = match acquired {
            Ok((i, _suboptimal)) => i,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate(present_mode, probe)?;
                return Ok(None);
            }
            Err(e) => return Err(anyhow::Error::new(e).context("vkAcquireNextImageKHR")),
        };
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { device.reset_fences(&[f.done]) }.context("vkResetFences")?;
        Ok(Some(index))
    }

    /// Waits for this slot's previous frame (submitted FRAMES_IN_FLIGHT frames ago, so the
    /// frame just before it may still be running), then takes its GPU time from the
    /// timestamps it wrote and gives the slot the current vertices.
    fn finish_slot(&mut self) -> Result<()> {
        let f = &mut self.frames[self.frame];
        // SAFETY: the fence stays alive while waited on.
        unsafe { self.ctx.device.wait_for_fences(&[f.done], true, u64::MAX) }
            .context("vkWaitForFences")?;
        if f.timed {
            // The fence saw the frame complete, so its queries are available: no stall.
            self.stats.gpu_ms = f.timestamps.elapsed_ms_ready(&self.ctx)?;
        }
        if f.placed != self.placement {
            match self.prepared.gpu_setup() {
                // With the GPU set-up a turn changes only the slot's block region; the
                // object-space vertices change only with a rebuild.
                Some(setup) => {
                    if f.built != self.built {
                        f.upload(&self.ctx, bytemuck::cast_slice(setup.vertices))?;
                    }
                    let r = self.renderer.as_mut().context("renderer")?;
                    r.write_setup(slot_region(self.frame), &setup.block)?;
                }
                None => f.upload(&self.ctx, bytemuck::cast_slice(&self.prepared.vertices))?,
            }
            (f.placed, f.built) = (self.placement, self.built);
            self.stats.uploads += 1;
        }
        Ok(())
    }

    /// Records the slot's command buffer: the renderer's frame, the blit of the shown target
    /// into swapchain image `index`, with `shot` its copy into the screenshot buffer, and the
    /// transition for presentation.
    fn record(&self, index: u32, probe: Option<usize>, shot: bool) -> Result<()> {
        let sc = self.swapchain.as_ref().context("swapchain")?;
        let renderer = self.renderer.as_ref().context("renderer")?;
        let device = &self.ctx.device;
        let cmd = self.frames[self.frame].cmd;
        let image = sc.images[index as usize];
        let (source, _) = renderer.target(probe.unwrap_or(0)).context("target")?;
        // SAFETY: this slot's fence was waited for in `acquire`, so its command buffer is not
        // in use; it comes from a pool made with RESET_COMMAND_BUFFER.
        unsafe {
            device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .context("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device
                .begin_command_buffer(cmd, &begin)
                .context("vkBeginCommandBuffer")?;
        }
        let f = &self.frames[self.frame];
        let slot = Slot {
            vertices: f.vertices.as_ref().context("slot vertices")?.buffer,
            timestamps: &f.timestamps,
            setup_region: slot_region(self.frame),
        };
        renderer.record_into(&self.ctx, cmd, &slot);
        self.record_blit(cmd, source, image, sc.extent);
        let mut last = (
            vk::PipelineStageFlags2::BLIT,
            vk::AccessFlags2::TRANSFER_WRITE,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        );
        if let (true, Some(buffer)) = (shot, &self.screenshot) {
            last = self.record_screenshot(cmd, image, sc.extent, buffer, last);
        }
        // Last transfer -> presentation (the semaphore signal orders it for the engine).
        let present = (
            vk::PipelineStageFlags2::NONE,
            vk::AccessFlags2::NONE,
            vk::ImageLayout::PRESENT_SRC_KHR,
        );
        let to_present = image_barrier(image, COLOUR, 1, last, present);
        pipeline_barrier(device, cmd, &[], &[to_present]);
        // SAFETY: the buffer comes from this device's pool and no submission is using it.
        unsafe { device.end_command_buffer(cmd) }.context("vkEndCommandBuffer")
    }

    /// The shown target, blitted into the swapchain image at the same size.
    fn record_blit(
        &self,
        cmd: vk::CommandBuffer,
        source: vk::Image,
        image: vk::Image,
        extent: vk::Extent2D,
    ) {
        let device = &self.ctx.device;
        // Attachment writes -> blit reads on the target; the swapchain image's old contents
        // are discarded, and the blit waits for the acquire (the submission's wait stage).
        let attachment_written = (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        );
        let blit_read = (
            vk::PipelineStageFlags2::BLIT,
            vk::AccessFlags2::TRANSFER_READ,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        );
        let acquired = (
            vk::PipelineStageFlags2::BLIT,
            vk::AccessFlags2::NONE,
            vk::ImageLayout::UNDEFINED,
        );
        let blit_write = (
            vk::PipelineStageFlags2::BLIT,
            vk::AccessFlags2::TRANSFER_WRITE,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        );
        let to_blit = [
            image_barrier(source, COLOUR, 1, attachment_written, blit_read),
            image_barrier(image, COLOUR, 1, acquired, blit_write),
        ];
        pipeline_barrier(device, cmd, &[], &to_blit);
        let corner = vk::Offset3D {
            x: extent.width as i32,
            y: extent.height as i32,
            z: 1,
        };
        let region = vk::ImageBlit::default()
            .src_subresource(colour_layers())
            .src_offsets([vk::Offset3D::default(), corner])
            .dst_subresource(colour_layers())
            .dst_offsets([vk::Offset3D::default(), corner]);
        // Same size, so NEAREST copies texel for texel; the blit converts RGBA to the
        // swapchain's BGRA.
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe {
            device.cmd_blit_image(
                cmd,
                source,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::NEAREST,
            )
        };
    }

    /// The swapchain image copied into `buffer` for the host; returns the image's last scope.
    fn record_screenshot(
        &self,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        extent: vk::Extent2D,
        buffer: &Buffer,
        blitted: Scope,
    ) -> Scope {
        let device = &self.ctx.device;
        let copy_read = (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_READ,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        );
        // Blit writes -> copy reads on the swapchain image.
        let to_copy = image_barrier(image, COLOUR, 1, blitted, copy_read);
        pipeline_barrier(device, cmd, &[], &[to_copy]);
        let copy = layer_copy(0, 0, extent);
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe {
            device.cmd_copy_image_to_buffer(
                cmd,
                image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.buffer,
                &[copy],
            )
        };
        copy_to_host_barrier(device, cmd);
        copy_read
    }

    /// Submits the slot's command buffer (waiting for the acquire at the blit, signalling the
    /// image's own semaphore and the slot's fence) and queues the image for presentation.
    fn submit_and_present(&mut self, index: u32) -> Result<Result<bool, vk::Result>> {
        self.count_overlap()?;
        let f = &mut self.frames[self.frame];
        f.timed = true;
        let f = &self.frames[self.frame];
        let sc = self.swapchain.as_ref().context("swapchain")?;
        let device = &self.ctx.device;
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(f.acquired)
            .stage_mask(vk::PipelineStageFlags2::BLIT)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.rendered[index as usize])
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(f.cmd)];
        let submit = [vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signals)];
        // SAFETY: recorded command buffers, semaphores and fence in the states the spec
        // requires; all outlive the wait that follows.
        unsafe { device.queue_submit2(self.ctx.queue, &submit, f.done) }
            .context("vkQueueSubmit2")?;
        let swapchains = [sc.swapchain];
        let indices = [index];
        let wait = [self.rendered[index as usize]];
        let present = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and its render semaphore is signalled by the
        // submission above; the swapchain outlives the present.
        Ok(unsafe { sc.loader.queue_present(self.ctx.queue, &present) })
    }

    /// Counts this submission as overlapped when the previous frame's fence is still
    /// unsignalled: the CPU is a frame ahead of the GPU, which is what two slots are for.
    fn count_overlap(&mut self) -> Result<()> {
        self.stats.frames += 1;
        let previous = &self.frames[(self.frame + FRAMES_IN_FLIGHT - 1) % FRAMES_IN_FLIGHT];
        // SAFETY: the fence is alive; reading its status has no other requirement.
        let done = unsafe { self.ctx.device.get_fence_status(previous.done) }
            .context("vkGetFenceStatus")?;
        if !done {
            self.stats.overlapped += 1;
        }
        Ok(())
    }

    /// Waits for slot `slot`'s frame and returns the screenshot as RGBA8.
    fn read_screenshot(&self, slot: usize) -> Result<(u32, u32, Vec<u8>)> {
        let sc = self.swapchain.as_ref().context("swapchain")?;
        let done = self.frames[slot].done;
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { self.ctx.device.wait_for_fences(&[done], true, u64::MAX) }
            .context("vkWaitForFences")?;
        let bytes = self
            .screenshot
            .as_ref()
            .context("screenshot buffer")?
            .mapped()?;
        let bgra = sc.format == vk::Format::B8G8R8A8_UNORM;
        let rgba: Vec<u8> = bytes
            .chunks_exact(4)
            .flat_map(|p| {
                if bgra {
                    [p[2], p[1], p[0], p[3]]
                } else {
                    [p[0], p[1], p[2], p[3]]
                }
            })
            .collect();
        Ok((sc.extent.width, sc.extent.height, rgba))
    }

    /// The title shows the GPU time of the last frame that finished.
    fn show_gpu_time(&self) {
        if let Some(ms) = self.stats.gpu_ms {
            self.window.set_title(&format!(
                "reflectbump: {} ({ms:.2} GPU ms)",
                crate::conform::case_name(&self.prepared.scene)
            ));
        }
    }
}

fn colour_layers() -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers::default()
        .aspect_mask(COLOUR)
        .layer_count(1)
}

/// The set-up block region of frame slot `frame`: region 0 is the renderer's own.
fn slot_region(frame: usize) -> u32 {
    const _: () = assert!(FRAMES_IN_FLIGHT < crate::render::SETUP_REGIONS as usize);
    frame as u32 + 1
}
