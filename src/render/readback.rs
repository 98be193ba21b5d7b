//! Running a recorded frame and reading back what it drew and how long it took.

use anyhow::{Context as _, Result};
use ash::vk;

use super::record::{probe_target, Copies};
use super::{Frame, FrameTiming, Probe, Renderer};
use crate::vk::Context;

impl Renderer {
    /// The colour target (0) or a probe attachment (1..=4) and its format.
    pub fn target(&self, index: usize) -> Option<(vk::Image, vk::Format)> {
        self.targets.get(index).map(|t| (t.image, t.format))
    }

    /// Draws one frame and measures it: GPU time from the timestamps, CPU time around submit
    /// and wait, and fragment-shader invocations where the device counts them.
    pub fn frame(&self, ctx: &Context) -> Result<FrameTiming> {
        let start = std::time::Instant::now();
        ctx.one_time_submit(|cmd| self.record(ctx, cmd, Copies::None))?;
        let cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        let fragment_invocations = match self.statistics {
            Some(pool) => {
                let mut count = [0u64; 1];
                // SAFETY: a query of live handles; ash sizes the output.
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

    /// Draws one frame and copies only `probe` into the read-back buffer and out of it: a
    /// sweep's million-pixel grid reads 16 MB instead of all five targets' 68 MB (lavapipe's
    /// copies are the CPU's memcpy).
    pub fn read_back_probe(&self, ctx: &Context, probe: Probe) -> Result<Vec<[f32; 4]>> {
        anyhow::ensure!(
            self.probes,
            "{probe:?} read back from a renderer without probes"
        );
        ctx.one_time_submit(|cmd| self.record(ctx, cmd, Copies::Probe(probe)))?;
        Ok(self.probe_texels(self.readback.mapped()?, probe))
    }

    /// `probe`'s texels in the read-back bytes. RGBA32F texels are [f32; 4] in the host's byte
    /// order; the copy needs no alignment of the mapped bytes.
    fn probe_texels(&self, bytes: &[u8], probe: Probe) -> Vec<[f32; 4]> {
        let pixels = (u64::from(self.width) * u64::from(self.height)) as usize;
        let start = self.offsets[probe_target(probe)] as usize;
        bytemuck::pod_collect_to_vec(&bytes[start..start + pixels * 16])
    }

    /// Draws one frame and reads every target back.
    pub fn read_back(&self, ctx: &Context) -> Result<Frame> {
        ctx.one_time_submit(|cmd| self.record(ctx, cmd, Copies::All))?;
        let pixels = u64::from(self.width) * u64::from(self.height);
        let bytes = self.readback.mapped()?;
        let colour_len = (pixels * 4) as usize;
        let probes = self
            .probes
            .then(|| Probe::ALL.map(|p| self.probe_texels(bytes, p)));
        let vertex_probe = match self.setup.as_ref().and_then(|s| s.probe.as_ref()) {
            Some(probe) => Some(bytemuck::pod_collect_to_vec(probe.mapped()?)),
            None => None,
        };
        Ok(Frame {
            width: self.width,
            height: self.height,
            rgba: bytes[..colour_len].to_vec(),
            probes,
            vertex_probe,
            gpu_ms: self.timestamps.elapsed_ms(ctx)?,
        })
    }
}
