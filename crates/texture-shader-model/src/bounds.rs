//! Stage-by-stage verification of probe images: for every pixel whose coverage is certain, the
//! interval each stage's value may lie in (from the pixel's own inputs and the spec's rounding
//! bounds, `interval`), against the GPU's value; observed error / allowed error per stage.
//! docs/error-bounds.md derives the bounds.

use rayon::prelude::*;

use super::interval::{self, dot, Format, Iv, Iv3, FP16, FP32};
use super::quad::LevelSpans;
pub use super::stage_stats::{ProbeReport, StageStat};
use super::{sample, ModelFrame, SampleChoice, StageValues};
use crate::program::{ReflectForm, Technique};
use crate::texture::NormalFormat;

/// The stages a probe records, in program order.
pub const STAGES: [&str; 5] = ["operand", "dots", "eye", "lookup", "face"];

/// The allowed box of each probed stage at one pixel; `None` where a stage has no value.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageBoxes {
    /// The decoded stage-0 operand n (the normal, or (ds, dt, 1)).
    pub operand: Option<Iv3>,
    /// The DOT_PRODUCT results N' (two of them for DOT_PRODUCT_TEXTURE_2D).
    pub dots: Option<Iv3>,
    /// The eye vector E = (q1, q2, q3) (reflect).
    pub eye: Option<Iv3>,
    /// The cube direction (reflect, per-vertex) or the dependent (s', t', 0).
    pub lookup: Option<Iv3>,
}

pub(super) fn box_of(lo: [f64; 4], hi: [f64; 4]) -> Iv3 {
    [0, 1, 2].map(|k| Iv::new(lo[k], hi[k]))
}

/// The hull of one coordinate set over the evaluation points, plus 4 ULP of fp32 interpolation.
pub(super) fn attribute(tcs: &[[[f64; 4]; 4]], set: usize, comps: [usize; 3]) -> Iv3 {
    comps.map(|c| {
        let iv = tcs
            .iter()
            .map(|tc| Iv::point(tc[set][c]))
            .reduce(Iv::hull)
            .expect("one point at least");
        iv.round(4.0, FP32)
    })
}

/// R's interval in a formulation; the guard's fallbacks join it where it may fire.
#[inline(always)]
pub fn reflect_box(form: ReflectForm, n: Iv3, e: Iv3) -> Iv3 {
    let f: Format = if form == ReflectForm::Fp16 {
        FP16
    } else {
        FP32
    };
    // The guard's -E is the fp32 E in every formulation (glsl `defined_direction`).
    let e32 = e;
    let (n, e) = if form == ReflectForm::Fp16 {
        let convert = |v: Iv3| [v[0].convert(f), v[1].convert(f), v[2].convert(f)];
        (convert(n), convert(e))
    } else {
        (n, e)
    };
    let two = Iv::point(2.0);
    let r = match form {
        ReflectForm::Division | ReflectForm::Fp16 => {
            let k = two.mul(dot(n, e, f), f).div(interval::dot_self(n, f), f);
            interval::sub3(interval::scale(n, k, f), e, f)
        }
        ReflectForm::Normalize => {
            let nh = interval::scale(n, interval::dot_self(n, f).inverse_sqrt(f), f);
            let i = e.map(|c| Iv::new(-c.hi, -c.lo));
            let d = two.mul(dot(nh, i, f), f);
            interval::sub3(i, interval::scale(nh, d, f), f)
        }
        ReflectForm::DivisionFree => {
            let a = interval::scale(n, two.mul(dot(n, e, f), f), f);
            let b = interval::scale(e, interval::dot_self(n, f), f);
            interval::sub3(a, b, f)
        }
    };
    let may_guard = r.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite())
        || r.iter().all(|c| c.contains_zero());
    if may_guard {
        let minus = |c: Iv| Iv::new(-c.hi, -c.lo);
        let minus_e = [minus(e32[0]), minus(e32[1]), minus(e32[2])];
        let fallback = if e32.iter().all(|c| c.contains_zero()) {
            interval::hull3(minus_e, [Iv::point(0.0), Iv::point(0.0), Iv::point(-1.0)])
        } else {
            minus_e
        };
        interval::hull3(r, fallback)
    } else {
        r
    }
}

#[inline(always)]
fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub(super) fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    cosine(a, b).clamp(-1.0, 1.0).acos()
}

/// The cosine of the angle between a and b, unclamped (`angle` without its acos, which the
/// lane-wise check takes per lane: the rest is vector arithmetic).
#[inline(always)]
pub(super) fn cosine(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b))
}

/// The largest angle between `truth` and a vector of the box: at a corner, since the angle to
/// a fixed direction is quasi-convex below 90 degrees; pi if the box reaches the origin or is
/// unbounded.
pub(super) fn angle_bound(b: Iv3, truth: [f64; 3]) -> f64 {
    widest_angle(least_cosine(b, truth))
}

/// The least cosine between `truth` and a corner of the box; -inf (which no cosine is) if the
/// box reaches the origin or is unbounded. acos falls as the cosine rises, so the widest corner
/// is the one of least cosine: one acos instead of eight (the sweeps evaluate this for every
/// one of 2^25 pixels).
#[inline(always)]
pub(super) fn least_cosine(b: Iv3, truth: [f64; 3]) -> f64 {
    if b.iter().all(|c| c.contains_zero())
        || b.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite())
    {
        return f64::NEG_INFINITY;
    }
    let norm_truth = norm(truth);
    interval::corners(b)
        .iter()
        .map(|v| {
            let d = (v[0] * truth[0] + v[1] * truth[1] + v[2] * truth[2]) / (norm(*v) * norm_truth);
            d.clamp(-1.0, 1.0)
        })
        .fold(1.0, f64::min)
}

/// `angle_bound` from `least_cosine`: pi past 90 degrees or where the box reaches the origin.
pub(super) fn widest_angle(least_cosine: f64) -> f64 {
    if least_cosine == f64::NEG_INFINITY {
        return std::f64::consts::PI;
    }
    let worst = least_cosine.acos();
    if worst > std::f64::consts::FRAC_PI_2 {
        std::f64::consts::PI
    } else {
        worst
    }
}

/// The largest face-coordinate distance from `st_truth` over the box's corners: sc/|ma| is
/// linear-fractional, so along the box its extremes are at corners, as long as the whole box
/// lies on the face's side (otherwise the whole face, 1).
fn face_bound(b: Iv3, face: usize, st_truth: [f64; 2]) -> f64 {
    if b.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite()) {
        return 1.0;
    }
    let mut worst: f64 = 0.0;
    for v in interval::corners(b) {
        let (_, _, ma) = crate::texture::face_components(face, v);
        if !sample::major_sign_matches(face, v) || ma <= 0.0 {
            return 1.0;
        }
        let st = crate::texture::face_coords(face, v);
        worst = worst
            .max((st[0] - st_truth[0]).abs())
            .max((st[1] - st_truth[1]).abs());
    }
    worst.min(1.0)
}

/// observed / allowed for one component: allowed is the distance from the truth to the box's
/// edge on the side the GPU value lies.
pub(super) fn component_ratio(gpu: f64, truth: f64, b: Iv) -> f64 {
    let err = (gpu - truth).abs();
    let allowed = if gpu >= truth {
        b.hi - truth
    } else {
        truth - b.lo
    };
    if err == 0.0 {
        0.0
    } else if allowed <= 0.0 {
        f64::INFINITY
    } else {
        err / allowed
    }
}

/// How far a texel's conversion to floating point may be from the exact value, relative.
/// Vulkan "Fixed-Point Data Conversions" defines the value (c / (2^b - 1) for UNORM), and
/// "Floating-Point Computation" bounds how it is computed: outside shaders, "such as texture
/// image specification and sampling", results need only be "accurate to about 1 part in
/// 10^5". 10^-5 lies between 2^-17 and 2^-16; "about" does not say which, so the looser one.
pub const TEXEL_CONVERSION_RELATIVE: f64 = 1.0 / 65536.0;

/// How exactly a check takes a fetched texel's conversion to floating point: the sweeps and the
/// hard cases know each pixel's texel (NEAREST at its centre), so this is all that stands
/// between the texel and the shader's arithmetic they judge. (The scene cases' texel box is a
/// whole step of the format wide already, the CTS's colour threshold.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conversion {
    /// Exact, then rounded to fp32: the Pass bound, which keeps the checks sharp enough to see
    /// fp32 arithmetic (lavapipe converts to within 1e-8).
    Strict,
    /// Within the spec's accuracy (`TEXEL_CONVERSION_RELATIVE`) and one step of the format
    /// besides (1/255, 1/127, 1/32767), the VK-GL-CTS's own conversion precision where it reads
    /// sampled texels back as floats (vktTextureFilteringExplicitLodTests.cpp `getPrecision`:
    /// tcu::NormalizedFormat of the channel's bits, one fewer for SNORM). A check that passes
    /// only with it is a QualityWarning, "within specification, but not of high quality", as
    /// the CTS's own retry at lower precision is ("Inaccurate filtering results").
    Relaxed,
}

impl Conversion {
    /// The relative and the absolute slack of a texel of `format`.
    pub fn slack(self, format: NormalFormat) -> (f64, f64) {
        match self {
            Conversion::Strict => (0.0, 0.0),
            Conversion::Relaxed => (TEXEL_CONVERSION_RELATIVE, format.texel_format().step()),
        }
    }
}

/// A fetched texel component `c` as the shader may receive it: `slack` (relative, absolute;
/// `Conversion::slack`) and the fp32 rounding of the result.
#[inline(always)]
pub fn converted_texel(c: f64, (relative, absolute): (f64, f64)) -> Iv {
    let iv = Iv::point(c).round(relative / FP32.ulp + 1.0, FP32);
    Iv {
        lo: iv.lo - absolute,
        hi: iv.hi + absolute,
    }
}

/// The decoded stage-0 operand's box from the filtered texel's box (fp32 arithmetic).
#[inline(always)]
pub fn decode_box(format: NormalFormat, t: Iv3) -> Iv3 {
    let one = Iv::point(1.0);
    match format {
        NormalFormat::Rgb8 => {
            let expand = |c: Iv| Iv::point(2.0).mul(c, FP32).sub(one, FP32);
            [expand(t[0]), expand(t[1]), expand(t[2])]
        }
        NormalFormat::Hilo8 | NormalFormat::Hilo16 => {
            let z = one
                .sub(t[0].square(FP32), FP32)
                .sub(t[1].square(FP32), FP32)
                .sqrt_clamped(FP32);
            [t[0], t[1], z]
        }
        NormalFormat::Rgba16f => t,
    }
}

impl ModelFrame<'_> {
    /// R's box for the reflect program at evaluation points `tcs` with the stage-0 texel box
    /// [lo, hi].
    pub(super) fn reflect_lookup_box(
        &self,
        tcs: &[[[f64; 4]; 4]],
        lo: [f64; 4],
        hi: [f64; 4],
    ) -> Iv3 {
        let n = decode_box(self.params.normal_format, box_of(lo, hi));
        let rows = [1, 2, 3].map(|i| attribute(tcs, i, [0, 1, 2]));
        let dots = rows.map(|r| dot(r, n, FP32));
        let e = [1, 2, 3].map(|i| attribute(tcs, i, [3, 3, 3])[0]);
        reflect_box(self.params.reflect_form, dots, e)
    }

    /// The allowed boxes of every probed stage at pixel (x, y), and the truth there; `None`
    /// where the coverage is in doubt.
    pub fn stage_boxes(&self, x: u32, y: u32) -> Option<(StageBoxes, StageValues)> {
        let cov = self.raster.at(x, y);
        let f = cov.nominal?;
        if !cov.alternatives.is_empty() || cov.background_possible {
            return None;
        }
        let tri = &self.raster.triangles[f.triangle];
        if tri.ill_conditioned(self.precision.sub_pixel_bits) {
            return None;
        }
        let tcs = self.jittered_coordinates(tri, &f, x, y);
        let truth = super::shade::<f64>(
            &self.params.truth(),
            &self.textures,
            &tcs[0],
            &SampleChoice::default(),
        );
        let spans = self.level_spans(tri, &f, x, y);
        let b = self.boxes_at(&tcs, &spans);
        Some((b, truth))
    }

    /// The allowed box of every probed stage over the evaluation points `tcs`, with stage 0
    /// reading the levels in `spans`.
    pub(super) fn boxes_at(&self, tcs: &[[[f64; 4]; 4]], spans: &LevelSpans) -> StageBoxes {
        let p = &self.params;
        let texel = || {
            let (lo, hi) = self.stage0_box(self.stage0_chain(), spans.stage0.clone(), tcs);
            box_of(lo, hi)
        };
        let mut b = StageBoxes::default();
        match p.technique {
            Technique::Reflect => {
                let n = decode_box(p.normal_format, texel());
                let rows = [1, 2, 3].map(|i| attribute(tcs, i, [0, 1, 2]));
                let dots = rows.map(|r| dot(r, n, FP32));
                let e = [1, 2, 3].map(|i| attribute(tcs, i, [3, 3, 3])[0]);
                b.operand = Some(n);
                b.dots = Some(dots);
                b.eye = Some(e);
                b.lookup = Some(reflect_box(p.reflect_form, dots, e));
            }
            Technique::PerVertex => b.lookup = Some(attribute(tcs, 0, [0, 1, 2])),
            Technique::Offset | Technique::OffsetScale => {
                let t = texel();
                // OFFSET_PROJECTIVE_TEXTURE_2D's base is (s/q, t/q), OpFDiv's 2.5 ulp.
                let [s1, t1, q1] = attribute(tcs, 1, [0, 1, 3]);
                let q1 = p.projective.offset.then_some(q1);
                let div = |c: Iv| q1.map_or(c, |q| c.div(q, FP32));
                let st = [div(s1), div(t1)];
                let a = p.offset_matrix.map(|v| Iv::point(f64::from(v)));
                let s = st[0].add(a[0].mul(t[0], FP32).add(a[2].mul(t[1], FP32), FP32), FP32);
                let tt = st[1].add(a[1].mul(t[0], FP32).add(a[3].mul(t[1], FP32), FP32), FP32);
                b.operand = Some([t[0], t[1], Iv::point(0.0)]);
                b.lookup = Some([s, tt, Iv::point(0.0)]);
            }
            Technique::DotTexture2d => {
                let t = texel();
                let rows = [1, 2].map(|i| attribute(tcs, i, [0, 1, 2]));
                let uv = rows.map(|r| dot(r, t, FP32));
                b.operand = Some(t);
                b.dots = Some([uv[0], uv[1], Iv::point(0.0)]);
                b.lookup = Some([uv[0], uv[1], Iv::point(0.0)]);
            }
        }
        b
    }

    /// Checks the four probe images of a frame stage by stage.
    pub fn check_probes(&self, probes: &[Vec<[f32; 4]>; 4]) -> ProbeReport {
        // The pixels are independent; the bands merge in row order, so the worst pixel is the
        // first of the largest ratio, as in one pass.
        let mut report = self
            .quad_row_bands()
            .map(|rows| {
                let mut part = ProbeReport::empty(&STAGES);
                for y in rows {
                    for x in 0..self.width {
                        self.probe_pixel(&mut part, probes, x, y);
                    }
                }
                part
            })
            .reduce(|| ProbeReport::empty(&STAGES), ProbeReport::merge);
        report.stages.retain(|s| s.checked > 0 || s.non_finite > 0);
        report.lod = self.check_lod_probes(&probes[0], &probes[3]);
        report
    }

    /// Counts one pixel's probes into `part`.
    fn probe_pixel(&self, part: &mut ProbeReport, probes: &[Vec<[f32; 4]>; 4], x: u32, y: u32) {
        let at = (y * self.width + x) as usize;
        let gpu: [[f64; 4]; 4] = std::array::from_fn(|k| probes[k][at].map(f64::from));
        // The w of the operand and lookup probes is a λ (textureQueryLod), which may be
        // -inf where a coordinate does not change over the quad (log2 of ρ = 0): the LOD
        // probes judge it (`check_lod_probes`), not the stage values.
        let stage_values = |k: usize| &gpu[k][..3];
        if (0..4).any(|k| stage_values(k).iter().any(|v| !v.is_finite())) {
            part.non_finite += 1;
            for k in 0..4 {
                part.stages[k].non_finite +=
                    usize::from(stage_values(k).iter().any(|v| !v.is_finite()));
            }
            return;
        }
        for (i, m) in self.pixel_measures(x, y, &gpu) {
            let s = &mut part.stages[i];
            s.checked += 1;
            s.unbounded += usize::from(m.unbounded);
            s.max_observed = s.max_observed.max(m.observed);
            if m.ratio > s.max_ratio {
                s.max_ratio = m.ratio;
                s.worst_pixel = Some((x, y));
            }
        }
    }

    /// One pixel's probes against their boxes, as (index into `STAGES`, measure) for each
    /// stage the program has; none where the pixel is not covered.
    fn pixel_measures(&self, x: u32, y: u32, gpu: &[[f64; 4]; 4]) -> Vec<(usize, Measure)> {
        let Some((b, truth)) = self.stage_boxes(x, y) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let component_stages = [
            (0, b.operand, truth.n),
            (1, b.dots, truth.n_prime),
            (2, b.eye, truth.e),
        ];
        for (i, bx, t) in component_stages {
            let Some(bx) = bx else { continue };
            let g = [gpu[i][0], gpu[i][1], gpu[i][2]];
            let measure = Measure {
                observed: (0..3).map(|k| (g[k] - t[k]).abs()).fold(0.0, f64::max),
                ratio: (0..3)
                    .map(|k| component_ratio(g[k], t[k], bx[k]))
                    .fold(0.0, f64::max),
                unbounded: bx.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite()),
            };
            out.push((i, measure));
        }
        let Some(lb) = b.lookup else { return out };
        let g = [gpu[3][0], gpu[3][1], gpu[3][2]];
        if matches!(
            self.params.technique,
            Technique::Reflect | Technique::PerVertex
        ) {
            let err = self.precision.coordinate_relative_error;
            out.extend(cube_lookup_measures(lb, truth.r, g, err));
        } else {
            let t = [truth.st_prime[0], truth.st_prime[1]];
            let measure = Measure {
                observed: (0..2).map(|k| (g[k] - t[k]).abs()).fold(0.0, f64::max),
                ratio: (0..2)
                    .map(|k| component_ratio(g[k], t[k], lb[k]))
                    .fold(0.0, f64::max),
                unbounded: false,
            };
            out.push((3, measure));
        }
        out
    }
}

/// One stage at one pixel: the largest |GPU - truth|, its ratio to what the bound allows, and
/// whether the bound is unbounded there.
struct Measure {
    observed: f64,
    ratio: f64,
    unbounded: bool,
}

/// A cube lookup's two measures: the angle of the GPU's R from the truth against its bound
/// (`lookup`), and the face coordinates on the truth's face, or any face a tie allows (`face`).
fn cube_lookup_measures(lb: Iv3, truth: [f64; 3], g: [f64; 3], err: f64) -> [(usize, Measure); 2] {
    let bound = angle_bound(lb, truth);
    let observed = angle(g, truth);
    let ratio = if observed == 0.0 {
        0.0
    } else if bound == 0.0 {
        f64::INFINITY
    } else {
        observed / bound
    };
    let lookup = Measure {
        observed,
        ratio,
        unbounded: bound >= std::f64::consts::PI,
    };
    let face = crate::texture::select_face(truth);
    let gpu_face = crate::texture::select_face(g);
    let face_measure = if gpu_face == face {
        let st_t = crate::texture::face_coords(face, truth);
        let st_g = crate::texture::face_coords(face, g);
        let observed = (st_t[0] - st_g[0]).abs().max((st_t[1] - st_g[1]).abs());
        let allowed = face_bound(lb, face, st_t) + err;
        Measure {
            observed,
            ratio: if observed == 0.0 {
                0.0
            } else {
                observed / allowed
            },
            unbounded: allowed >= 1.0,
        }
    } else {
        let allowed = sample::candidate_faces(truth, err.max(bound)).contains(&gpu_face);
        Measure {
            observed: 0.0,
            ratio: if allowed { 0.0 } else { f64::INFINITY },
            unbounded: false,
        }
    };
    [(3, lookup), (4, face_measure)]
}
