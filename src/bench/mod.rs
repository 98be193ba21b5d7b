//! `reflectbump bench`: GPU time of every technique and variant against two floor passes, the
//! error each buys against the exact reflection, time against resolution, and the CPU model's
//! own rate. Speed lives here, never in a timed test.

use serde::Serialize;

mod compare;
mod errors;
mod pair;
pub mod plot;
mod profile;
mod run;
mod table;
mod variants;
mod vertices;

pub use compare::{paired_interval, paired_ratio, unpaired_ratio, Ratio, Verdict};
pub use pair::{compare_with_saved, run_pair, PairReport, PairRow};
pub use profile::{profiles, Part, Profile};
pub use run::run;
pub use table::{table_row, TABLE_COLUMNS};
pub use variants::{variants, Key, Variant};
pub use vertices::{VertexBound, VertexPoint};

#[derive(Clone, Debug)]
pub struct BenchOptions {
    pub width: u32,
    pub height: u32,
    /// Timed frames per variant (after the warm-up).
    pub frames: usize,
    pub warmup: usize,
    /// Image sides of the resolution sweep.
    pub sweep_sizes: Vec<u32>,
    pub sweep_frames: usize,
    /// Fewer variants and sizes: a smoke run of a few seconds.
    pub quick: bool,
    /// Keep only the variants whose name contains one of these (the floors and `reflect`
    /// always run: every ratio and the CPU model's rate need them); empty keeps all.
    pub only: Vec<String>,
    /// Where the timed variants run their per-vertex set-up.
    pub setup: crate::scene::Setup,
    /// The vertex sweep's frame, torus segments and patch grids (empty skips the sweep).
    pub vertex_frame: (u32, u32),
    pub torus_segments: Vec<u32>,
    pub patch_grids: Vec<u32>,
}

impl BenchOptions {
    pub fn full() -> Self {
        Self {
            width: 3840,
            height: 2160,
            frames: 15,
            warmup: 3,
            sweep_sizes: vec![256, 512, 1024, 2048, 4096],
            sweep_frames: 5,
            quick: false,
            only: Vec::new(),
            setup: crate::scene::Setup::Cpu,
            vertex_frame: (1920, 1080),
            torus_segments: vec![16, 32, 64, 128, 256, 512, 1024],
            patch_grids: vec![24, 48, 96, 192, 384, 512],
        }
    }

    pub fn quick() -> Self {
        Self {
            width: 256,
            height: 256,
            // Enough rounds for a median's bootstrap interval to mean something (compare.rs).
            frames: 7,
            warmup: 1,
            sweep_sizes: vec![128, 256],
            sweep_frames: 2,
            quick: true,
            only: Vec::new(),
            setup: crate::scene::Setup::Cpu,
            vertex_frame: (256, 256),
            torus_segments: vec![16, 64],
            patch_grids: vec![24, 96],
        }
    }
}

/// Order statistics of a sample.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Stats {
    pub median: f64,
    pub p5: f64,
    pub p95: f64,
    pub min: f64,
    pub mean: f64,
    pub stddev: f64,
}

pub fn stats(samples: &[f64]) -> Stats {
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return Stats::default();
    }
    let at = |q: f64| s[((s.len() - 1) as f64 * q).round() as usize];
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let var = s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / s.len() as f64;
    Stats {
        median: at(0.5),
        p5: at(0.05),
        p95: at(0.95),
        min: s[0],
        mean,
        stddev: var.sqrt(),
    }
}

/// What a variant's result costs and buys.
#[derive(Clone, Debug, Default, Serialize)]
pub struct VariantResult {
    pub name: String,
    pub group: String,
    pub gpu_ms: Stats,
    pub cpu_ms: Stats,
    pub mpix_per_s: f64,
    pub fragment_invocations: Option<u64>,
    /// SPIR-V instructions of the fragment program (where the time goes, with the fetches).
    pub spirv_instructions: usize,
    /// The same once specialised to the variant's constants (spirv-opt; none without it).
    pub spirv_specialised: Option<usize>,
    /// Median GPU time over the median of the floor passes.
    pub ratio_to_fill: f64,
    pub ratio_to_fetch: f64,
    /// The 95 % interval of `ratio_to_fetch`, the variant's and the floor's frames of each
    /// round resampled together (compare.rs).
    pub ratio_to_fetch_interval: compare::Ratio,
    /// Every timed frame's GPU time, in round order: what `bench --compare` reads back.
    pub gpu_frames_ms: Vec<f64>,
    /// What the variant buys, measured on the frame it times; none for the floors and the
    /// cost passes, which are not correct programs.
    #[serde(flatten)]
    pub errors: Option<Errors>,
    #[serde(skip)]
    pub frames: Vec<(f64, f64)>,
}

/// A variant's errors on its timed frame.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Errors {
    /// Angle between the variant's reflection direction and the exact bumpy reflection:
    /// max, p99, mean (radians), over covered pixels. EMBM's (s', t') is turned back into the
    /// direction its sphere map shows.
    pub angle_max: f64,
    pub angle_p99: f64,
    pub angle_mean: f64,
    /// Colour against the variant's own f64 model (8-bit steps).
    pub colour_max: u8,
    pub colour_mean: f64,
    pub colour_over_1: usize,
}

/// The resolution sweep of one variant.
#[derive(Clone, Debug, Serialize)]
pub struct ScalePoint {
    pub variant: String,
    pub side: u32,
    pub pixels: u64,
    pub gpu_ms: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub device: serde_json::Value,
    pub settings: serde_json::Value,
    pub variants: Vec<VariantResult>,
    pub scale: Vec<ScalePoint>,
    /// Fitted exponent k of time ~ pixels^k per swept variant, over all sizes and over the
    /// sizes of 1024^2 pixels and more (where the fixed cost of a frame no longer dominates).
    pub scale_exponents: Vec<(String, f64, f64)>,
    /// The CPU model's shading rate at the bench frame (Mpix/s): one thread, all threads, and
    /// lavapipe's (or the GPU's) rate on the same frame, and the ratio of all threads to it.
    pub cpu_model: serde_json::Value,
    /// GPU and host time against vertex count, CPU against GPU set-up.
    pub vertex_sweep: Vec<VertexPoint>,
    pub vertex_bound: Vec<VertexBound>,
    /// Where each technique's time goes, in units of floor.fetch (profile.rs).
    pub profiles: Vec<Profile>,
}

/// Least-squares slope of y on x.
pub fn fit_slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}
