//! The LOD probes: the λ the GPU computed for each lookup (textureQueryLod, the w of the
//! operand and lookup probes) held against the interval the spec allows there (`quad`,
//! `lod`), and measured against the ideal λ (`nominal_lod::ideal_lambdas`).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::interval::Iv;
use super::ModelFrame;
use crate::program::LodMode;

/// One lookup's LOD figures over a frame.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct LodStat {
    /// `stage0`, or the dependent lookup: `cube` or `env`.
    pub lookup: String,
    /// Pixels whose λ was checked (coverage certain, a mip chain, every quad pixel valued).
    pub checked: usize,
    /// Pixels whose GPU λ lies outside the interval the spec allows.
    pub outside: usize,
    /// How far the farthest GPU λ lies outside its interval (0 when none does).
    #[serde(with = "crate::json_float")]
    pub max_excess: f64,
    /// |d'(GPU λ) - d'(ideal λ)| with d' = clamp(λ, 0, q), the image level the lookup reads
    /// ("Image Level(s) Selection"; below 0 both magnify): the largest, and the 99th
    /// percentile.
    #[serde(with = "crate::json_float")]
    pub max_error: f64,
    /// The 99th percentile of the error.
    #[serde(with = "crate::json_float")]
    pub p99_error: f64,
    /// Where the largest excess is, else where the largest error is.
    pub worst_pixel: Option<(u32, u32)>,
    /// How far into its interval the farthest GPU λ inside it lies: |λ - ideal λ| over the
    /// distance from the ideal to the interval's end on that side (the bound's tightness).
    #[serde(with = "crate::json_float", default)]
    pub max_reach: f64,
}

impl LodStat {
    fn new(lookup: &str) -> Self {
        Self {
            lookup: lookup.to_string(),
            ..Default::default()
        }
    }
}

/// A pixel (x, y) and, per lookup, its GPU λ, the interval allowed and the ideal λ.
type LodSample = (u32, u32, [Option<(f64, Iv, f64)>; 2]);

/// How far `v` lies outside `iv`.
fn excess(v: f64, iv: Iv) -> f64 {
    // An infinite λ inside an interval that reaches its infinity is in it (ρ = 0 or ∞).
    if iv.contains(v) {
        return 0.0;
    }
    (iv.lo - v).max(v - iv.hi).max(0.0)
}

impl ModelFrame<'_> {
    /// The LOD figures of every mip-mapped implicit-LOD lookup of the program (none for a
    /// one-level scene). `operand` and `lookup` are the two probes whose w holds λ.
    pub fn check_lod_probes(&self, operand: &[[f32; 4]], lookup: &[[f32; 4]]) -> Vec<LodStat> {
        let levels = &self.textures.levels;
        let technique = self.params.technique;
        let dependent_name = if technique.uses_cube() { "cube" } else { "env" };
        let dependent_levels = if technique.uses_cube() {
            levels.cube.len()
        } else {
            levels.env.len()
        };
        let mut stats = [LodStat::new("stage0"), LodStat::new(dependent_name)];
        let q = [levels.stage0.len(), dependent_levels].map(|n| n.saturating_sub(1) as f64);
        let wanted = [
            levels.stage0.len() > 1,
            dependent_levels > 1 && self.params.lod == LodMode::Implicit,
        ];
        if !wanted.iter().any(|&w| w) {
            return Vec::new();
        }
        let mut errors: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        let mut worst_error = [0.0f64; 2];
        for (x, y, samples) in self.lod_samples(operand, lookup) {
            for (k, sample) in samples.into_iter().enumerate() {
                let Some((gpu, allowed, ideal)) = sample.filter(|_| wanted[k]) else {
                    continue;
                };
                let s = &mut stats[k];
                s.checked += 1;
                let e = excess(gpu, allowed);
                if e == 0.0 && allowed.lo.is_finite() && allowed.hi.is_finite() {
                    let side = if gpu >= ideal {
                        allowed.hi - ideal
                    } else {
                        ideal - allowed.lo
                    };
                    if side > 0.0 {
                        s.max_reach = s.max_reach.max((gpu - ideal).abs() / side);
                    }
                }
                if e > 0.0 || gpu.is_nan() {
                    s.outside += 1;
                    if e >= s.max_excess {
                        s.max_excess = e;
                        s.worst_pixel = Some((x, y));
                    }
                }
                let err = (gpu.clamp(0.0, q[k]) - ideal.clamp(0.0, q[k])).abs();
                if err.is_finite() {
                    errors[k].push(err);
                    if err > worst_error[k] && s.outside == 0 {
                        worst_error[k] = err;
                        s.worst_pixel = Some((x, y));
                    }
                }
            }
        }
        for k in 0..2 {
            let e = &mut errors[k];
            e.sort_by(f64::total_cmp);
            stats[k].max_error = e.last().copied().unwrap_or(0.0);
            stats[k].p99_error = e
                .get((e.len() as f64 * 0.99) as usize)
                .or(e.last())
                .copied()
                .unwrap_or(0.0);
        }
        stats
            .into_iter()
            .zip(wanted)
            .filter(|(s, w)| *w && s.checked > 0)
            .map(|(s, _)| s)
            .collect()
    }

    /// Per pixel of certain coverage, in row order: each lookup's GPU λ, the interval allowed
    /// and the ideal λ (`None` where it has none). The model's work, by `quad_row_bands`; the
    /// figures are then taken in row order, as one pass would.
    fn lod_samples(&self, operand: &[[f32; 4]], lookup: &[[f32; 4]]) -> Vec<LodSample> {
        let cube = self.params.technique.uses_cube();
        let bands: Vec<Vec<_>> = self
            .quad_row_bands()
            .map(|rows| {
                let pixels = rows.flat_map(|y| (0..self.width).map(move |x| (x, y)));
                pixels
                    .filter_map(|(x, y)| {
                        let cov = self.raster.at(x, y);
                        let f = cov
                            .nominal
                            .filter(|_| cov.alternatives.is_empty() && !cov.background_possible)?;
                        let tri = &self.raster.triangles[f.triangle];
                        let spans = self.level_spans(tri, &f, x, y);
                        let ideal = self.ideal_lambdas(f.triangle, x, y);
                        let at = (y * self.width + x) as usize;
                        let gpu = [f64::from(operand[at][3]), f64::from(lookup[at][3])];
                        let dependent = if cube {
                            spans.cube_lambda
                        } else {
                            spans.env_lambda
                        };
                        let allowed = [spans.stage0_lambda, dependent];
                        Some((
                            x,
                            y,
                            std::array::from_fn(|k| ideal[k].map(|i| (gpu[k], allowed[k], i))),
                        ))
                    })
                    .collect()
            })
            .collect();
        bands.into_iter().flatten().collect()
    }
}
