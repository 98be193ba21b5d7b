//! GPU time from timestamp queries (Vulkan "Timestamp Queries"): ticks are masked to the queue
//! family's timestampValidBits and multiplied by timestampPeriod (nanoseconds per tick).

use anyhow::{ensure, Context as _, Result};
use ash::vk;

use super::context::Context;

pub struct TimestampPair {
    pool: vk::QueryPool,
}

impl TimestampPair {
    pub fn new(ctx: &Context) -> Result<Self> {
        ensure!(
            ctx.info.timestamp_valid_bits > 0 && ctx.info.timestamp_period_ns > 0.0,
            "NotSupported: the queue has no timestamps (timestampValidBits {}, timestampPeriod {})",
            ctx.info.timestamp_valid_bits,
            ctx.info.timestamp_period_ns
        );
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(2);
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let pool = unsafe { ctx.device.create_query_pool(&info, None) }
            .context("vkCreateQueryPool (timestamps)")?;
        Ok(Self { pool })
    }

    /// Resets the pair; must be recorded outside a rendering scope.
    pub fn reset(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe { ctx.device.cmd_reset_query_pool(cmd, self.pool, 0, 2) };
    }

    /// Writes timestamp 0 (begin) or 1 (end) once all earlier commands have completed.
    pub fn write(&self, ctx: &Context, cmd: vk::CommandBuffer, index: u32) {
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe {
            ctx.device.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pool,
                index,
            )
        };
    }

    /// Milliseconds between the two timestamps of a completed submission.
    pub fn elapsed_ms(&self, ctx: &Context) -> Result<f64> {
        // WAIT so both values are available.
        self.query(ctx, vk::QueryResultFlags::WAIT)?
            .context("vkGetQueryPoolResults (timestamps) with WAIT returned NOT_READY")
    }

    /// The same without waiting: `None` while the frame that writes them has not finished
    /// (the viewer asks only after its fence said it has, so the read never stalls).
    pub fn elapsed_ms_ready(&self, ctx: &Context) -> Result<Option<f64>> {
        self.query(ctx, vk::QueryResultFlags::empty())
    }

    fn query(&self, ctx: &Context, flags: vk::QueryResultFlags) -> Result<Option<f64>> {
        let mut ticks = [0u64; 2];
        // 64_BIT because valid bits may exceed 32.
        // SAFETY: a query of live handles; ash sizes the output.
        let read = unsafe {
            ctx.device.get_query_pool_results(
                self.pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | flags,
            )
        };
        match read {
            Ok(()) => {}
            Err(vk::Result::NOT_READY) => return Ok(None),
            Err(e) => return Err(e).context("vkGetQueryPoolResults (timestamps)"),
        }
        let bits = ctx.info.timestamp_valid_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        // Wrapping difference: the counter may overflow once between the two writes.
        let delta = (ticks[1] & mask).wrapping_sub(ticks[0] & mask) & mask;
        Ok(Some(
            delta as f64 * f64::from(ctx.info.timestamp_period_ns) * 1e-6,
        ))
    }

    pub fn destroy(self, ctx: &Context) {
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { ctx.device.destroy_query_pool(self.pool, None) };
    }
}
