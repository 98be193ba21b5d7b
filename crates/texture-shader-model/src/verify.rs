//! The candidates: every colour range an implementation may produce at a pixel that misses the
//! reference, from the vertex positions, filter weights, coordinate rounding and cube faces
//! the spec leaves open.

use std::ops::RangeInclusive;

use super::quad::LevelSpans;
use super::raster::{interpolate, Fragment, ScreenTriangle};
use super::sample;
use super::shade::signed_operand;
use super::stages::{self, decode_normal};
use super::{Expect, Filter, ModelFrame};
use crate::program::Technique;
use crate::texture::{NormalFormat, Texture2d};

impl<'a> ModelFrame<'a> {
    /// Every outcome a conformant implementation may produce at (x, y): one per candidate
    /// fragment (either triangle near an edge), plus the clear colour where coverage is in
    /// doubt.
    pub fn candidates(&self, x: u32, y: u32) -> Vec<Expect> {
        let cov = self.raster.at(x, y);
        let mut out = Vec::new();
        if cov.background_possible {
            out.push(Expect::Range {
                lo: self.clear,
                hi: self.clear,
            });
        }
        for f in cov.nominal.iter().chain(&cov.alternatives) {
            out.extend(self.fragment_outcomes(f, x, y));
        }
        out
    }

    /// The texture coordinates where an implementation may evaluate the attributes: at the
    /// pixel centre and the four corners of a square of one sub-pixel unit around it, each with
    /// the attribute planes set up from the snapped vertices and from the exact ones.
    pub(super) fn jittered_coordinates(
        &self,
        tri: &ScreenTriangle,
        f: &Fragment,
        x: u32,
        y: u32,
    ) -> Vec<[[f64; 4]; 4]> {
        // Sized once and filled in place: growing from one entry reallocated twice per pixel
        // (glibc's arena lock then contended on the verifier's threads), and the slots' array
        // of ten optional attribute sets was copied on the way (perf, tests/gpu.rs).
        let mut out = Vec::with_capacity(11);
        out.push(interpolate(self.vertices, tri, f.bary));
        out.extend(
            self.jitter_barys(tri, f.triangle, x, y)
                .into_iter()
                .flatten()
                .map(|b| interpolate(self.vertices, tri, b)),
        );
        out
    }

    /// The attributes at the pixel centre and the four corners of a square of one sub-pixel
    /// unit around it, each from the snapped vertices' planes and the exact ones, in that fixed
    /// order (the centre's two first): slot k is the same choice at every pixel (`None` where a
    /// plane has no value).
    pub(super) fn jitter_slots(
        &self,
        tri: &ScreenTriangle,
        triangle: usize,
        x: u32,
        y: u32,
    ) -> [Option<[[f64; 4]; 4]>; 10] {
        self.jitter_barys(tri, triangle, x, y)
            .map(|bary| bary.map(|b| interpolate(self.vertices, tri, b)))
    }

    /// `jitter_slots`' barycentrics, slot by slot.
    fn jitter_barys(
        &self,
        tri: &ScreenTriangle,
        triangle: usize,
        x: u32,
        y: u32,
    ) -> [Option<[f64; 3]>; 10] {
        let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        let u = 2f64.powi(-(self.precision.sub_pixel_bits as i32));
        let offsets = [(0.0, 0.0), (-u, -u), (u, -u), (-u, u), (u, u)];
        std::array::from_fn(|k| {
            let (dx, dy) = offsets[k / 2];
            if k % 2 == 0 {
                tri.fragment_at(triangle, px + dx, py + dy).map(|g| g.bary)
            } else {
                tri.exact_bary(px + dx, py + dy)
            }
        })
    }

    /// The per-channel range of stage 0's filtered texel (and of MAG) over every place the
    /// attributes may be evaluated (the bounding box of `tcs`, plus 4 ULP of fp32
    /// interpolation) and every level in `levels` of its `chain`, widened by the fetch's slack
    /// (`Precision::fetch_slack`: exact for a plain NEAREST read, one step of the format for a
    /// blend, which lavapipe's 8-bit filter path rounds to; CTS LookupPrecision::colorThreshold).
    ///
    /// Inside one bilinear quad the filtered value is bilinear in the weights, so its extremes
    /// over the box are at the box's corners, with weights snapped down at the low corner and up
    /// at the high one (subTexelPrecisionBits). A box that spans several quads (a minified,
    /// aliasing map) gets the range of every texel it touches, as CTS computes candidate texels
    /// from coordinate bounds. Between two levels a LINEAR mipmap blend is a convex combination,
    /// so the hull of the levels' ranges holds it whatever the blend weight.
    pub(super) fn stage0_box(
        &self,
        chain: &[Texture2d],
        levels: RangeInclusive<usize>,
        tcs: &[[[f64; 4]; 4]],
    ) -> ([f64; 4], [f64; 4]) {
        let (lo, hi, _) = self.stage0_box_quads(chain, levels, tcs);
        (lo, hi)
    }

    /// Stage 0's (s, t) ranges over `tcs`, each end widened by the interpolation's ULPs, and
    /// for a projective stage by the quotient's: s and q each within their interpolation's
    /// ULPs, then OpFDiv's 2.5 (`freedoms`' Interpolation and Division rows).
    pub(super) fn stage0_st(&self, tcs: &[[[f64; 4]; 4]]) -> ([f64; 2], [f64; 2]) {
        use crate::freedoms::{DIVISION_ULPS, INTERPOLATION_ULPS};
        let projective = self.params.projective.stage0;
        let ulps = if projective {
            2.0 * INTERPOLATION_ULPS + DIVISION_ULPS
        } else {
            INTERPOLATION_ULPS
        };
        let ulp = |c: f64| ulps * f64::from(f32::EPSILON) * c.abs().max(1.0);
        let st: Vec<[f64; 2]> = tcs
            .iter()
            .map(|tc| stages::projected::<f64>(tc[0], projective))
            .collect();
        let range = |k: usize| {
            let lo = st
                .iter()
                .map(|c| c[k] - ulp(c[k]))
                .fold(f64::INFINITY, f64::min);
            let hi = st
                .iter()
                .map(|c| c[k] + ulp(c[k]))
                .fold(f64::NEG_INFINITY, f64::max);
            [lo, hi]
        };
        (range(0), range(1))
    }

    /// `stage0_box`, and whether the box stays within one bilinear quad on every level.
    fn stage0_box_quads(
        &self,
        chain: &[Texture2d],
        levels: RangeInclusive<usize>,
        tcs: &[[[f64; 4]; 4]],
    ) -> ([f64; 4], [f64; 4], bool) {
        let (s, t) = self.stage0_st(tcs);
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut one_quad = true;
        for tex in &chain[levels] {
            let (l, h, q) = self.stage0_level_box(tex, s, t);
            sample::include(&mut lo, &mut hi, l, Some(h));
            one_quad &= q;
        }
        (lo, hi, one_quad)
    }

    /// One level's range over the (s, t) box, and whether the box stays in one bilinear cell.
    fn stage0_level_box(
        &self,
        tex: &Texture2d,
        s: [f64; 2],
        t: [f64; 2],
    ) -> ([f64; 4], [f64; 4], bool) {
        let filter = self.textures.stage0_filter;
        let mip = self.textures.levels.stage0_mip;
        let (bits, slack) = self.precision.stage0_fetch(tex.format, filter, mip);
        let wrap = self.textures.stage0_wrap;
        // Whether the box stays in one bilinear cell, whatever the filter (a NEAREST box there
        // touches at most four texels, whose corners still bound R).
        let cell =
            sample::cell_axes(s, tex.width, bits).zip(sample::cell_axes(t, tex.height, bits));
        let one_quad = cell.is_some();
        let (lo, hi) = match cell {
            Some((sa, ta)) if filter == Filter::Linear => {
                sample::texture2d_cell_range(tex, wrap, sa, ta)
            }
            _ => sample::texture2d_range(tex, wrap, filter, s, t),
        };
        let (lo, hi) = crate::frame::widen_fetch((lo, hi), slack);
        (lo, hi, one_quad)
    }

    fn fragment_outcomes(&self, f: &Fragment, x: u32, y: u32) -> Vec<Expect> {
        let tri = &self.raster.triangles[f.triangle];
        if tri.ill_conditioned(self.precision.sub_pixel_bits) {
            // A sliver: another snapping may put its attributes anywhere among its vertices'.
            return vec![Expect::Any];
        }
        let tcs = self.jittered_coordinates(tri, f, x, y);
        let spans = self.level_spans(tri, f, x, y);
        self.outcomes_at(&tcs, &spans)
    }

    /// The outcomes of the program evaluated anywhere in `tcs`, its lookups reading the levels
    /// in `spans`.
    pub(super) fn outcomes_at(&self, tcs: &[[[f64; 4]; 4]], spans: &LevelSpans) -> Vec<Expect> {
        match self.params.technique {
            Technique::Reflect => self.reflect_outcome(tcs, spans),
            Technique::PerVertex => {
                let directions: Vec<[f64; 3]> = tcs
                    .iter()
                    .map(|tc| [tc[0][0], tc[0][1], tc[0][2]])
                    .collect();
                self.cube_outcome(&directions, spans, 0.0)
            }
            Technique::Offset | Technique::OffsetScale => self.offset_outcome(tcs, spans),
            Technique::DotTexture2d => self.dot_texture_2d_outcome(tcs, spans),
        }
    }

    /// The corners of stage 0's texel box in the channels the program reads: the dependent
    /// coordinates are smooth in the texel, and over a box this small their linearisation
    /// error is second order in the box size.
    fn stage0_corners(
        &self,
        tcs: &[[[f64; 4]; 4]],
        spans: &LevelSpans,
        channels: usize,
    ) -> Vec<[f64; 4]> {
        let (lo, hi) = self.stage0_box(self.stage0_chain(), spans.stage0.clone(), tcs);
        corners_of(lo, hi, channels)
    }

    /// DOT_PRODUCT_REFLECT_CUBE_MAP: R at every corner of the normal's texel box and every
    /// jittered coordinate set.
    fn reflect_outcome(&self, tcs: &[[[f64; 4]; 4]], spans: &LevelSpans) -> Vec<Expect> {
        match self.reflect_directions(tcs, spans) {
            Some((directions, curvature)) => self.cube_outcome(&directions, spans, curvature),
            None => {
                // A box over several quads is too large for its corners to bound R (the map
                // from texel to R is far from linear there), and fp16's R is not within the
                // corners' fp32 error: enclose R by interval arithmetic instead.
                let (lo, hi) = self.stage0_box(self.stage0_chain(), spans.stage0.clone(), tcs);
                let r = self.reflect_lookup_box(tcs, lo, hi);
                self.cube_outcome_box(r, spans)
            }
        }
    }

    /// R at every corner of the normal's texel box and every jittered coordinate set, and how
    /// far (relative to |R|) R over the box may lie outside their hull (`curvature`); `None`
    /// where the box spans several bilinear quads, is not small against its distance from
    /// the origin, or R is computed in fp16.
    pub(super) fn reflect_directions(
        &self,
        tcs: &[[[f64; 4]; 4]],
        spans: &LevelSpans,
    ) -> Option<(Vec<[f64; 3]>, f64)> {
        let p = &self.params;
        // The fp16 formulation's R carries fp16's error, far beyond the fp32 coordinate
        // error the corners are widened by (`coordinate_error`): its interval enclosure
        // (`reflect_lookup_box` in FP16) bounds it instead.
        if p.reflect_form == crate::program::ReflectForm::Fp16 {
            return None;
        }
        let (lo, hi, one_quad) =
            self.stage0_box_quads(self.stage0_chain(), spans.stage0.clone(), tcs);
        if !one_quad {
            return None;
        }
        let curvature = self.curvature(tcs, lo, hi)?;
        let channels = match p.normal_format {
            NormalFormat::Rgb8 | NormalFormat::Rgba16f => 3,
            NormalFormat::Hilo8 | NormalFormat::Hilo16 => 2,
        };
        let mut directions = Vec::new();
        for texel in corners_of(lo, hi, channels) {
            let n = decode_normal::<f32>(p.normal_format, texel);
            for tc in tcs {
                let n_prime = [
                    stages::dot_product(tc[1], n),
                    stages::dot_product(tc[2], n),
                    stages::dot_product(tc[3], n),
                ];
                let e = [tc[1][3] as f32, tc[2][3] as f32, tc[3][3] as f32];
                directions.push(stages::reflect_by_form(p.reflect_form, n_prime, e).map(f64::from));
            }
        }
        Some((directions, curvature))
    }

    /// How far, relative to |R|, R over the texel box [lo, hi] may lie outside the hull of R
    /// at its corners: the corners' N' span a parallelepiped (the decode is linear) or a
    /// bilinear patch (HILO's z) within Δz of one, and R is smooth in N' away from 0.
    /// - R = 2 (u.E) u - E with u = N'/|N'| has ‖∂R‖ <= 4|E|/|N'| and ‖∂²R‖ <= 16|E|/|N'|^2
    ///   (‖∂u‖ <= 1/|N'|, ‖∂²u‖ <= 3/|N'|^2), so off a polytope of half-diameter ρ the
    ///   Taylor remainder at each vertex and inside adds 2 · 8|E| (ρ/|N'|)^2.
    /// - z = sqrt(1 - x^2 - y^2) has ‖∇²z‖ <= 1/z^3: over a texel box of half-width h the
    ///   surface lies within h^2/z^3 of the corners' bilinear patch, which moves N' by
    ///   ‖M‖ h^2/z^3 and R by 4|E|/|N'| times that.
    ///
    /// `None` where the box is not small against its distance from 0 (ρ > |N'|/4, a border
    /// texel, a vanishing normal, HILO at the rim), where its corners bound nothing.
    fn curvature(&self, tcs: &[[[f64; 4]; 4]], lo: [f64; 4], hi: [f64; 4]) -> Option<f64> {
        use super::bounds::{attribute, box_of, decode_box};
        use super::interval::{dot, FP32};
        let format = self.params.normal_format;
        let texel = box_of(lo, hi);
        let n = decode_box(format, texel);
        let rows = [1, 2, 3].map(|i| attribute(tcs, i, [0, 1, 2]));
        let dots = rows.map(|r| dot(r, n, FP32));
        let rho = 3f64.sqrt() * dots.iter().map(|c| 0.5 * (c.hi - c.lo)).fold(0.0, f64::max);
        let nearest = dots
            .iter()
            .map(|c| {
                if c.contains_zero() {
                    0.0
                } else {
                    c.lo.abs().min(c.hi.abs())
                }
            })
            .map(|m| m * m)
            .sum::<f64>()
            .sqrt();
        // NaN (an unbounded box) is no small box either.
        if rho.is_nan() || rho > nearest / CORNER_BOX_SIZE {
            return None;
        }
        let delta = rho / nearest;
        let mut extra = 16.0 * delta * delta;
        if matches!(format, NormalFormat::Hilo8 | NormalFormat::Hilo16) {
            let z = n[2].lo;
            if z.is_nan() || z <= 0.0 {
                return None;
            }
            let h = (0..2).map(|k| 0.5 * (hi[k] - lo[k])).fold(0.0, f64::max);
            let m = rows
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|c| c.lo.abs().max(c.hi.abs()).powi(2))
                        .sum::<f64>()
                })
                .sum::<f64>()
                .sqrt();
            extra += 4.0 * m * h * h / (z * z * z) / nearest;
        }
        Some(extra)
    }

    /// OFFSET_TEXTURE_2D (and _SCALE): the offset coordinates at every DSDT corner, and the
    /// scale's range from the mag texel's.
    fn offset_outcome(&self, tcs: &[[[f64; 4]; 4]], spans: &LevelSpans) -> Vec<Expect> {
        let p = &self.params;
        let mut coords = Vec::new();
        for texel in self.stage0_corners(tcs, spans, 2) {
            for tc in tcs {
                let d = [texel[0] as f32, texel[1] as f32];
                let base = stages::projected::<f32>(tc[1], p.projective.offset);
                coords.push(stages::offset_coords(base, p.offset_matrix, d).map(f64::from));
            }
        }
        let mut scale = ([1.0; 4], [1.0; 4]);
        if p.technique == Technique::OffsetScale {
            // The scale is monotone in mag; it scales RGB, not alpha.
            let (mlo, mhi) = self.stage0_box(self.mag_chain(), spans.stage0.clone(), tcs);
            let slo = stages::offset_scale(mlo[0], p.mag_scale, p.mag_bias);
            let shi = stages::offset_scale(mhi[0], p.mag_scale, p.mag_bias);
            scale = ([slo, slo, slo, 1.0], [shi, shi, shi, 1.0]);
        }
        self.env_outcomes(&coords, spans, scale)
    }

    /// DOT_PRODUCT_TEXTURE_2D: the two dot products at every corner of the operand's box.
    fn dot_texture_2d_outcome(&self, tcs: &[[[f64; 4]; 4]], spans: &LevelSpans) -> Vec<Expect> {
        let mut coords = Vec::new();
        for texel in self.stage0_corners(tcs, spans, 3) {
            let op = signed_operand::<f32>(texel);
            for tc in tcs {
                coords.push(
                    [
                        stages::dot_product(tc[1], op),
                        stages::dot_product(tc[2], op),
                    ]
                    .map(f64::from),
                );
            }
        }
        self.env_outcomes(&coords, spans, ([1.0; 4], [1.0; 4]))
    }
}

/// How many times its half-width an operand box must lie from the origin for its corners to
/// bound R (`reflect_directions`); nearer, the interval enclosure does.
const CORNER_BOX_SIZE: f64 = 4.0;

/// The corners of the box [lo, hi] in its first `channels` channels.
fn corners_of(lo: [f64; 4], hi: [f64; 4], channels: usize) -> Vec<[f64; 4]> {
    (0..(1u32 << channels))
        .map(|corner| {
            let mut texel = lo;
            for k in 0..channels {
                if corner & (1 << k) != 0 {
                    texel[k] = hi[k];
                }
            }
            texel
        })
        .collect()
}
