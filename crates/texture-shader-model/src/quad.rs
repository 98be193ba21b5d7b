//! The levels each lookup at a pixel may read: its implicit LOD taken over the pixel's 2 x 2
//! quad (`lod`), with the quad's other pixels evaluated on the same triangle's attribute planes,
//! inside it or not, as the helper invocations that supply a GPU's derivatives are (Vulkan
//! "Helper Invocations").

use std::ops::{Range, RangeInclusive};

use rayon::prelude::*;

use super::interval::{self, Iv, Iv3};
use super::lod::{self, Quad};
use super::raster::{Fragment, ScreenTriangle};
use super::shade::{levels_of, present};
use super::{MipMode, ModelFrame};
use crate::program::{LodMode, Technique};
use crate::texture::{CubeMap, Texture2d};

/// The levels each lookup may read at one pixel, level 0 alone for a one-level texture.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelSpans {
    pub stage0: RangeInclusive<usize>,
    pub env: RangeInclusive<usize>,
    pub cube: RangeInclusive<usize>,
    /// λ's interval for stage 0's lookup (its LOD probe is held against it).
    pub stage0_lambda: Iv,
    /// λ's interval for the dependent lookups, which blend their levels by it.
    pub env_lambda: Iv,
    pub cube_lambda: Iv,
}

impl LevelSpans {
    pub(super) fn base() -> Self {
        Self {
            stage0: 0..=0,
            env: 0..=0,
            cube: 0..=0,
            stage0_lambda: Iv::point(0.0),
            env_lambda: Iv::point(0.0),
            cube_lambda: Iv::point(0.0),
        }
    }
}

/// `jitter_slots`' slots: the pixel centre and the corners of the one-unit square, each on the
/// snapped and on the exact planes; the first two are the centre's.
const SLOTS: usize = 10;
const CENTRE_SLOTS: usize = 2;

/// How many quads' LOD work a frame keeps: three passes read it (the probe check, the LOD
/// probes, the candidates of the pixels off the reference), and a mip-mapped case spent half
/// its time making it again in each when only a few rows were kept. At about 0.7 KB a quad
/// (three 2 x 2 quads of boxes) this is 45 MB at most, every quad of a 256 x 256 frame (16 K
/// quads, most in one triangle); a larger frame falls back to the rows its bands are on.
const QUADS_KEPT: usize = 1 << 16;

/// What a quad gives its four pixels.
pub(super) struct QuadLod {
    stage0: RangeInclusive<usize>,
    stage0_lambda: Iv,
    dependent: Option<Dependent>,
    /// No attribute choice had a value at every pixel: any derivative, any level.
    unbounded: bool,
}

/// The dependent lookup's derivatives at each pixel of the quad (one value for all four with
/// implicit LOD, the pixel's own chain rule with `lod = "gradients"`), its coordinates' box at
/// each pixel, and the faces those may select (cube lookups).
struct Dependent {
    dx: Quad<Iv3>,
    dy: Quad<Iv3>,
    own: Quad<Iv3>,
    faces: Vec<usize>,
}

impl<'a> ModelFrame<'a> {
    pub(super) fn stage0_chain(&self) -> &'a [Texture2d] {
        levels_of(
            present(self.textures.stage0, "stage-0"),
            self.textures.levels.stage0,
        )
    }

    pub(super) fn mag_chain(&self) -> &'a [Texture2d] {
        levels_of(present(self.textures.mag, "mag"), self.textures.levels.mag)
    }

    pub(super) fn env_chain(&self) -> &'a [Texture2d] {
        levels_of(
            present(self.textures.env, "environment"),
            self.textures.levels.env,
        )
    }

    pub(super) fn cube_chain(&self) -> &'a [CubeMap] {
        levels_of(
            present(self.textures.cube, "cube"),
            self.textures.levels.cube,
        )
    }

    /// The frame's rows two at a time, on rayon, for the passes over every pixel (the probe
    /// check, the LOD probes): a band holds whole 2 x 2 quads, so the four pixels that share a
    /// quad's LOD work (`level_spans`) are in one task and the quad is made once.
    pub(super) fn quad_row_bands(&self) -> impl IndexedParallelIterator<Item = Range<u32>> {
        let height = self.height;
        (0..height.div_ceil(2))
            .into_par_iter()
            .map(move |band| 2 * band..(2 * band + 2).min(height))
    }

    /// The levels every lookup of the fragment `f` at (x, y) may read. The quad's work is done
    /// once for its four pixels (`quad_lod`, kept in `quads`).
    pub(super) fn level_spans(
        &self,
        tri: &ScreenTriangle,
        f: &Fragment,
        x: u32,
        y: u32,
    ) -> LevelSpans {
        let levels = &self.textures.levels;
        if !levels.any() {
            return LevelSpans::base();
        }
        if self.precision.any_lod {
            return self.any_level();
        }
        let key = (x & !1, y & !1, f.triangle);
        // Made outside the lock, so the verifier's bands (compare::compare) do not wait on
        // each other's quads; a band holds its quads' rows, so each is made once per pass.
        let cached = self
            .quads
            .lock()
            .expect("quad cache lock")
            .get(&key)
            .cloned();
        let quad = cached.unwrap_or_else(|| {
            let made = std::sync::Arc::new(self.quad_lod(tri, f.triangle, key.0, key.1));
            let mut cache = self.quads.lock().expect("quad cache lock");
            if cache.len() > (4 * self.width as usize).max(QUADS_KEPT) {
                cache.clear();
            }
            cache.entry(key).or_insert(made).clone()
        });
        if quad.unbounded || tri.ill_conditioned(self.precision.sub_pixel_bits) {
            return self.any_level();
        }
        let mut spans = LevelSpans {
            stage0: quad.stage0.clone(),
            stage0_lambda: quad.stage0_lambda,
            ..LevelSpans::base()
        };
        let Some(d) = &quad.dependent else {
            return spans;
        };
        let bits = self.precision.mipmap_bits;
        let (row, col) = ((y & 1) as usize, (x & 1) as usize);
        let (own, dx, dy) = (d.own[row][col], d.dx[row][col], d.dy[row][col]);
        match self.params.technique {
            Technique::Reflect | Technique::PerVertex => {
                // `Precision::neighbour_cube_lod`: with implicit LOD, the λ at any of the
                // quad's directions (explicit gradients are the pixel's own).
                let size = levels.cube[0].size;
                let at = |r: Iv3| lod::lambda_cube(dx, dy, r, &d.faces, size, bits);
                let neighbours =
                    self.precision.neighbour_cube_lod && self.params.lod == LodMode::Implicit;
                let quad: &[Iv3] = if neighbours {
                    d.own.as_flattened()
                } else {
                    &[]
                };
                let l = quad.iter().fold(at(own), |h, r| h.hull(at(*r)));
                spans.cube = lod::levels(l, levels.cube.len(), levels.cube_mip);
                spans.cube_lambda = l;
            }
            _ => {
                let env = &levels.env[0];
                let (dx, dy) = ([dx[0], dx[1]], [dy[0], dy[1]]);
                let l = lod::lambda_2d(dx, dy, env.width, env.height, bits);
                spans.env = lod::levels(l, levels.env.len(), levels.env_mip);
                spans.env_lambda = l;
            }
        }
        spans
    }

    /// What the quad at (x0, y0) on `triangle` gives all four of its pixels: stage 0's levels
    /// and the dependent lookup's derivatives.
    ///
    /// An implementation evaluates the attributes of all four pixels with one choice of plane
    /// and sample offset, so the derivatives are taken per choice (`jitter_slots`'s slot) and
    /// their hull kept: differences of one affine plane are exact, where boxes taken pixel by
    /// pixel would add the jitter twice.
    fn quad_lod(&self, tri: &ScreenTriangle, triangle: usize, x0: u32, y0: u32) -> QuadLod {
        let levels = &self.textures.levels;
        let slots = lod::quad_of(x0, y0)
            .map(|row| row.map(|(qx, qy)| self.jitter_slots(tri, triangle, qx, qy)));
        // The choices every pixel of the quad has a value for (a helper may sit where w = 0):
        // the centre on the snapped and on the exact planes and, where stage 0 reads NEAREST,
        // the four corners of the one-unit square too, each the same at the four pixels.
        // Another snapping rule moves the planes by up to a unit: which texel a NEAREST lookup
        // at a quad pixel reads may change with it, where a LINEAR one moves continuously and
        // its differences change only to second order. It also tilts them (`snap_tilt`,
        // applied to the differences).
        let taken = if self.textures.stage0_filter == crate::Filter::Nearest {
            SLOTS
        } else {
            CENTRE_SLOTS
        };
        let choices: Vec<Quad<[[f64; 4]; 4]>> = (0..taken)
            .filter_map(|k| {
                let [[a, b], [c, d]] = slots.each(|p| p[k]);
                Some([[a?, b?], [c?, d?]])
            })
            .collect();
        if choices.is_empty() {
            return QuadLod {
                stage0: 0..=0,
                stage0_lambda: Iv::EVERYTHING,
                dependent: None,
                unbounded: true,
            };
        }
        let bits = self.precision.mipmap_bits;
        let mut stage0 = 0..=0;
        let mut stage0_lambda = Iv::point(0.0);
        let chain0 = (self.params.technique != Technique::PerVertex).then(|| self.stage0_chain());
        if let Some(chain0) = chain0.filter(|c| c.len() > 1) {
            let st: Vec<Quad<[Iv; 2]>> = choices
                .iter()
                .map(|q| {
                    q.each(|tc| {
                        let (s, t) = self.stage0_st(std::slice::from_ref(tc));
                        [Iv::new(s[0], s[1]), Iv::new(t[0], t[1])]
                    })
                })
                .collect();
            let (dx, dy) = lod::quad_derivatives(&st);
            let k = tri.snap_tilt(self.precision.sub_pixel_bits);
            let (dx, dy) = (dx.map(|d| tilted(d, k)), dy.map(|d| tilted(d, k)));
            let l = lod::lambda_2d(dx, dy, chain0[0].width, chain0[0].height, bits);
            stage0 = lod::levels(l, chain0.len(), levels.stage0_mip);
            stage0_lambda = l;
        }
        let reads = match self.params.technique {
            Technique::Reflect | Technique::PerVertex => levels.cube.len() > 1,
            _ => levels.env.len() > 1,
        };
        let dependent = reads.then(|| {
            let mut d = self.dependent_derivatives(&choices, stage0.clone());
            let k = tri.snap_tilt(self.precision.sub_pixel_bits);
            for q in [&mut d.dx, &mut d.dy] {
                *q = q.map(|row| row.map(|v| v.map(|c| tilted(c, k))));
            }
            d
        });
        QuadLod {
            stage0,
            stage0_lambda,
            dependent,
            unbounded: false,
        }
    }

    /// The dependent lookup's derivatives over the quad. Its coordinates at the quad's pixels
    /// are taken once per attribute choice and per level stage 0 may read, each quad reading
    /// that one level: a LINEAR blend of two levels mixes their texels with one weight across
    /// the quad (the weight comes from λ, which is the same function of nearly the same
    /// derivatives at the four pixels), and the lookup's coordinates are smooth in the texel,
    /// so to first order the blend's derivatives lie in the hull of the pure levels'
    /// (docs/error-bounds.md, "Implicit LOD").
    fn dependent_derivatives(
        &self,
        choices: &[Quad<[[f64; 4]; 4]>],
        stage0: RangeInclusive<usize>,
    ) -> Dependent {
        let err = self.precision.coordinate_relative_error;
        let per_level: Vec<Quad<Iv3>> = stage0
            .clone()
            .flat_map(|k| {
                choices
                    .iter()
                    .map(move |q| q.each(|tc| self.lookup_box_at(std::slice::from_ref(tc), k)))
            })
            .collect();
        let own: Quad<Iv3> = std::array::from_fn(|row| {
            std::array::from_fn(|col| {
                per_level
                    .iter()
                    .map(|q| q[row][col])
                    .reduce(interval::hull3)
                    .expect("stage 0 reads a level")
            })
        });
        let faces = if self.params.technique.uses_cube() {
            lod::faces_of(own.iter().flatten().copied(), err)
        } else {
            Vec::new()
        };
        let (dx, dy) = if self.params.lod == LodMode::Gradients {
            self.chain_rule_derivatives(choices, stage0)
        } else if self.textures.levels.stage0_mip == MipMode::Nearest
            && stage0.start() != stage0.end()
        {
            // Each pixel of the quad takes its own stage-0 λ (fine derivatives), so where the
            // span crosses a level boundary a NEAREST mipmap may read one level at one pixel
            // and the next at its neighbour: the differences of the pixels' hulls over the
            // levels hold every such mix. (A LINEAR blend is continuous in λ, so its four
            // pixels' blends stay near one another and the pure levels bound them.)
            let (dx, dy) = lod::quad_derivatives(std::slice::from_ref(&own));
            ([[dx; 2]; 2], [[dy; 2]; 2])
        } else {
            let (dx, dy) = lod::quad_derivatives(&per_level);
            let (dx, dy) = self.blend_steps(dx, dy, &own, &stage0);
            ([[dx; 2]; 2], [[dy; 2]; 2])
        };
        Dependent { dx, dy, own, faces }
    }

    /// A LINEAR mipmap's blend weight δ at two neighbouring pixels of a quad may differ by
    /// 4 · 2^-mipmapPrecisionBits (each pixel's λ within 2^-bits, each δ quantised either way),
    /// which moves the dependent coordinates' difference by that times the distance between
    /// the levels' values (at most the pixels' hull over the levels): added to both
    /// derivatives where stage 0 blends levels.
    fn blend_steps(
        &self,
        dx: Iv3,
        dy: Iv3,
        own: &Quad<Iv3>,
        stage0: &RangeInclusive<usize>,
    ) -> (Iv3, Iv3) {
        if self.textures.levels.stage0_mip != MipMode::Linear || stage0.start() == stage0.end() {
            return (dx, dy);
        }
        let step = 4.0 * 2f64.powi(-(self.precision.mipmap_bits as i32));
        let spread: [f64; 3] = std::array::from_fn(|k| {
            own.iter()
                .flatten()
                .map(|b| b[k].hi - b[k].lo)
                .fold(0.0, f64::max)
        });
        let widen = |d: Iv3| {
            std::array::from_fn(|k| Iv {
                lo: d[k].lo - step * spread[k],
                hi: d[k].hi + step * spread[k],
            })
        };
        (widen(dx), widen(dy))
    }

    /// The dependent lookup's coordinates at one quad pixel with stage 0 reading `level`: for
    /// R, the box of its values at the corners of the texel's box (tight where the box lies in
    /// one bilinear quad, as `reflect_outcome` argues), else the interval enclosure.
    fn lookup_box_at(&self, tcs: &[[[f64; 4]; 4]], level: usize) -> Iv3 {
        let one = LevelSpans {
            stage0: level..=level,
            ..LevelSpans::base()
        };
        if self.params.technique == Technique::Reflect {
            if let Some((directions, curvature)) = self.reflect_directions(tcs, &one) {
                let err = self.precision.coordinate_relative_error + curvature;
                let m = directions
                    .iter()
                    .flatten()
                    .fold(1.0f64, |m, c| m.max(c.abs()));
                return std::array::from_fn(|k| {
                    let lo = directions
                        .iter()
                        .map(|d| d[k])
                        .fold(f64::INFINITY, f64::min);
                    let hi = directions
                        .iter()
                        .map(|d| d[k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    Iv::new(lo - err * m, hi + err * m)
                });
            }
        }
        self.boxes_at(tcs, &one)
            .lookup
            .expect("every program has a lookup")
    }

    /// Every level of every chain, with λ unbounded.
    fn any_level(&self) -> LevelSpans {
        let levels = &self.textures.levels;
        LevelSpans {
            stage0: 0..=self.stage0_levels().saturating_sub(1),
            env: 0..=levels.env.len().saturating_sub(1),
            cube: 0..=levels.cube.len().saturating_sub(1),
            stage0_lambda: Iv::EVERYTHING,
            env_lambda: Iv::EVERYTHING,
            cube_lambda: Iv::EVERYTHING,
        }
    }

    fn stage0_levels(&self) -> usize {
        self.textures.levels.stage0.len().max(1)
    }
}

/// A derivative's interval widened by `k` of its magnitude.
fn tilted(d: Iv, k: f64) -> Iv {
    let m = d.lo.abs().max(d.hi.abs());
    if !m.is_finite() || !k.is_finite() {
        return Iv::EVERYTHING;
    }
    Iv {
        lo: d.lo - k * m,
        hi: d.hi + k * m,
    }
}

/// `map` over a quad by reference.
pub(super) trait Each<T> {
    fn each<U>(&self, f: impl FnMut(&T) -> U) -> Quad<U>;
}

impl<T> Each<T> for Quad<T> {
    fn each<U>(&self, mut f: impl FnMut(&T) -> U) -> Quad<U> {
        let [[a, b], [c, d]] = self;
        let (a, b, c, d) = (f(a), f(b), f(c), f(d));
        [[a, b], [c, d]]
    }
}
