//! The height fields the normal, DSDT and MAG maps are made from: procedural (seeded bumps,
//! dimples and ripples) or a grey PNG, and their normals by central differences.

use glam::DVec3;
use rayon::prelude::*;

/// How many bumps, dimples and ripples a procedural field has.
const FEATURES: usize = 24;

/// A height field in [0, 1]-ish units on a periodic grid (the normal maps are sampled REPEAT).
#[derive(Clone, Debug)]
pub struct HeightField {
    /// The side in texels.
    pub size: u32,
    /// The heights, row by row, in [0, 1].
    pub h: Vec<f64>,
}

impl HeightField {
    /// Bumps, dimples and ripples at seeded random places; periodic in both directions so the
    /// REPEAT-sampled normal map has no seam.
    ///
    /// Made once per (size, seed) in a process (`super::kept`).
    pub fn procedural(size: u32, seed: u64) -> Self {
        static MADE: super::Kept<(u32, u64), HeightField> = super::Kept::new();
        super::kept(&MADE, (size, seed), || Self::generate(size, seed))
    }

    fn generate(size: u32, seed: u64) -> Self {
        let mut rng = fastrand::Rng::with_seed(seed);
        let n = size as usize;
        let mut h = vec![0.0; n * n];
        let features: [(f64, f64, f64, f64, u8); FEATURES] = std::array::from_fn(|i| {
            let kind = (i % 3) as u8;
            (
                rng.f64(),
                rng.f64(),
                0.04 + 0.08 * rng.f64(),
                0.5 + 0.5 * rng.f64(),
                kind,
            )
        });
        // Each feature's periodic offset along x depends on the column alone and along y on
        // the row alone: computed once per column and row, by the same operations as per
        // texel, so the field is bit-identical; the rows are independent and go to rayon
        // (a 2048x2048 field, one hard case's, took 1.8 s on one thread).
        let offset = |i: usize, centre: f64| {
            let c = (i as f64 + 0.5) / n as f64;
            (c - centre + 0.5).rem_euclid(1.0) - 0.5
        };
        let dx: Vec<[f64; FEATURES]> = (0..n)
            .map(|x| std::array::from_fn(|k| offset(x, features[k].0)))
            .collect();
        h.par_chunks_mut(n).enumerate().for_each(|(y, row)| {
            let dy: [f64; FEATURES] = std::array::from_fn(|k| offset(y, features[k].1));
            for (x, out) in row.iter_mut().enumerate() {
                let mut sum = 0.0;
                for (k, &(_, _, radius, amp, kind)) in features.iter().enumerate() {
                    let (dx, dy) = (dx[x][k], dy[k]);
                    let d2 = (dx * dx + dy * dy) / (radius * radius);
                    sum += match kind {
                        0 => amp * (-d2).exp(),
                        1 => -amp * (-d2).exp(),
                        _ => amp * 0.5 * (d2.sqrt() * 6.0).cos() * (-d2 * 0.25).exp(),
                    };
                }
                *out = sum;
            }
        });
        Self { size, h }
    }

    fn at(&self, x: i64, y: i64) -> f64 {
        let n = self.size as i64;
        self.h[(y.rem_euclid(n) * n + x.rem_euclid(n)) as usize]
    }

    /// Heights from a square grey image's RGBA8 texels (red channel / 255), `size` on a side.
    pub fn from_rgba8(size: u32, rgba: &[u8]) -> Self {
        let h = rgba
            .chunks_exact(4)
            .map(|p| f64::from(p[0]) / 255.0)
            .collect();
        Self { size, h }
    }

    /// Unit normals by central differences (periodic), n = normalize(-s dh/dx, -s dh/dy, 1)
    /// with dh in height units per texel times `size`, so `bump_scale` does not depend on the
    /// resolution. z > 0 always: the normals are a tangent-space hemisphere.
    pub fn normals(&self, bump_scale: f64) -> Vec<DVec3> {
        let n = self.size as i64;
        let k = bump_scale * self.size as f64 / 2.0 / 32.0;
        let mut out = Vec::with_capacity((n * n) as usize);
        for y in 0..n {
            for x in 0..n {
                let dx = self.at(x + 1, y) - self.at(x - 1, y);
                let dy = self.at(x, y + 1) - self.at(x, y - 1);
                out.push(DVec3::new(-k * dx, -k * dy, 1.0).normalize());
            }
        }
        out
    }
}
