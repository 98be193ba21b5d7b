//! The objects of a [`Renderer`] while `Renderer::new` makes them, and again while `destroy`
//! takes them apart: one place that knows the reverse creation order. Dropped after a failed
//! step it destroys what exists, so no `?` in `new` leaks an object or an allocation; `finish`
//! hands everything to the renderer.

use anyhow::{Context as _, Result};
use ash::vk;

use super::{DrawInput, Renderer, SetupBuffers};
use crate::vk::memory::{Buffer, Image};
use crate::vk::timing::TimestampPair;
use crate::vk::Context;

pub(super) struct Parts<'c> {
    ctx: &'c Context,
    pub images: Vec<Image>,
    pub samplers: Vec<vk::Sampler>,
    pub set_layout: vk::DescriptorSetLayout,
    pub descriptor_pool: vk::DescriptorPool,
    pub pipeline_layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
    pub targets: Vec<Image>,
    pub depth: Option<Image>,
    pub vertex_buffer: Option<Buffer>,
    pub index_buffer: Option<Buffer>,
    pub readback: Option<Buffer>,
    pub timestamps: Option<TimestampPair>,
    pub statistics: Option<vk::QueryPool>,
    pub setup: Option<SetupBuffers>,
}

impl<'c> Parts<'c> {
    pub fn new(ctx: &'c Context) -> Self {
        Self {
            ctx,
            images: Vec::new(),
            samplers: Vec::new(),
            set_layout: vk::DescriptorSetLayout::null(),
            descriptor_pool: vk::DescriptorPool::null(),
            pipeline_layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            targets: Vec::new(),
            depth: None,
            vertex_buffer: None,
            index_buffer: None,
            readback: None,
            timestamps: None,
            statistics: None,
            setup: None,
        }
    }

    /// Every object made: the renderer takes them, and `self` drops empty.
    pub fn finish(
        mut self,
        input: &DrawInput,
        extent: vk::Extent2D,
        set: vk::DescriptorSet,
        offsets: Vec<u64>,
    ) -> Result<Renderer> {
        let missing = "Renderer::new made every part before finish";
        let renderer = Renderer {
            width: input.width,
            height: input.height,
            extent,
            clear: input.clear,
            technique: input.technique,
            offset: input.offset,
            index_count: input.indices.len() as u32,
            probes: input.probes,
            images: std::mem::take(&mut self.images),
            samplers: std::mem::take(&mut self.samplers),
            set_layout: std::mem::take(&mut self.set_layout),
            descriptor_pool: std::mem::take(&mut self.descriptor_pool),
            set,
            pipeline_layout: std::mem::take(&mut self.pipeline_layout),
            pipeline: std::mem::take(&mut self.pipeline),
            targets: std::mem::take(&mut self.targets),
            offsets,
            depth: self.depth.take().context(missing)?,
            vertex_buffer: self.vertex_buffer.take().context(missing)?,
            index_buffer: self.index_buffer.take().context(missing)?,
            readback: self.readback.take().context(missing)?,
            timestamps: self.timestamps.take().context(missing)?,
            statistics: self.statistics.take(),
            setup: self.setup.take(),
        };
        Ok(renderer)
    }

    /// A renderer's objects, to be destroyed by dropping them.
    pub fn from_renderer(ctx: &'c Context, r: Renderer) -> Self {
        Self {
            ctx,
            images: r.images,
            samplers: r.samplers,
            set_layout: r.set_layout,
            descriptor_pool: r.descriptor_pool,
            pipeline_layout: r.pipeline_layout,
            pipeline: r.pipeline,
            targets: r.targets,
            depth: Some(r.depth),
            vertex_buffer: Some(r.vertex_buffer),
            index_buffer: Some(r.index_buffer),
            readback: Some(r.readback),
            timestamps: Some(r.timestamps),
            statistics: r.statistics,
            setup: r.setup,
        }
    }
}

impl Drop for Parts<'_> {
    /// Reverse creation order. Null handles are ignored by every vkDestroy* (and the
    /// descriptor set goes with its pool), so a part never made costs nothing.
    fn drop(&mut self) {
        let ctx = self.ctx;
        let device = &ctx.device;
        // SAFETY: every handle here was made on `device` by Renderer::new and is used by no
        // command buffer still executing: `one_time_submit` waits for its fence, and the
        // viewer waits for idle before it destroys a renderer.
        unsafe {
            if let Some(pool) = self.statistics.take() {
                device.destroy_query_pool(pool, None);
            }
        }
        for t in [self.timestamps.take()].into_iter().flatten() {
            t.destroy(ctx);
        }
        for b in [
            self.readback.take(),
            self.index_buffer.take(),
            self.vertex_buffer.take(),
        ]
        .into_iter()
        .flatten()
        {
            b.destroy(ctx);
        }
        for image in self.depth.take().into_iter().chain(self.targets.drain(..)) {
            image.destroy(ctx);
        }
        // SAFETY: as above.
        unsafe {
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
            for sampler in self.samplers.drain(..) {
                device.destroy_sampler(sampler, None);
            }
        }
        if let Some(setup) = self.setup.take() {
            for b in setup.probe.into_iter().chain([setup.uniform]) {
                b.destroy(ctx);
            }
        }
        for image in self.images.drain(..) {
            image.destroy(ctx);
        }
    }
}
