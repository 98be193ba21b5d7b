//! R's check at synthetic inputs (the sweeps and hard cases): the GPU's R at a known texel and
//! constant rows and eye, against the f64 truth, within the angle the interval bound allows.
//!
//! The sweeps make this check at 2^25 + 2^24 pixels, and one at a time it was most of their
//! time (perf: the interval products, the corner cosines and two acos a pixel, on one core
//! each). `check_lanes` makes it at `LANES` pixels at once, bit for bit: each step is a loop
//! over the lanes of the scalar step's own function (`bounds::reflect_box`, `interval::dot`,
//! ...), all `inline(always)`, which the compiler turns into vector instructions; only the two
//! acos are a call per lane. tests/stability.rs holds the two to the same bits.

use multiversion::multiversion;

use super::bounds::{
    angle, angle_bound, converted_texel, cosine, decode_box, least_cosine, reflect_box,
    widest_angle, Conversion,
};
use super::interval::{dot, Iv, Iv3, FP32};
use super::stages;
use crate::program::ReflectForm;
use crate::texture::NormalFormat;

/// The pixels `check_lanes` takes at once. The three sweeps took 13.4 user-seconds at 8 lanes,
/// 10.5-11.9 at 16, 9.0-10.2 at 32 and 9.4-10.0 at 64 (AVX2, one sitting).
pub const LANES: usize = 32;

type Lane = [f64; LANES];

/// An interval per lane, its ends as arrays, so a step over the lanes is a vector loop.
#[derive(Clone, Copy)]
struct Ivs {
    lo: Lane,
    hi: Lane,
}

type Ivs3 = [Ivs; 3];

#[inline(always)]
fn lane(f: impl Fn(usize) -> f64) -> Lane {
    let mut out = [0.0; LANES];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

#[inline(always)]
fn lane3(f: impl Fn(usize) -> [f64; 3]) -> [Lane; 3] {
    let mut out = [[0.0; LANES]; 3];
    for i in 0..LANES {
        for (o, c) in out.iter_mut().zip(f(i)) {
            o[i] = c;
        }
    }
    out
}

#[inline(always)]
fn ivs3(f: impl Fn(usize) -> Iv3) -> Ivs3 {
    let empty = Ivs {
        lo: [0.0; LANES],
        hi: [0.0; LANES],
    };
    let mut out = [empty; 3];
    for i in 0..LANES {
        for (o, c) in out.iter_mut().zip(f(i)) {
            o.lo[i] = c.lo;
            o.hi[i] = c.hi;
        }
    }
    out
}

#[inline(always)]
fn at3(v: &[Lane; 3], i: usize) -> [f64; 3] {
    [v[0][i], v[1][i], v[2][i]]
}

#[inline(always)]
fn iv_at3(v: &Ivs3, i: usize) -> Iv3 {
    let at = |k: usize| Iv {
        lo: v[k].lo[i],
        hi: v[k].hi[i],
    };
    [at(0), at(1), at(2)]
}

/// The texel known (NEAREST at a texel centre) up to its conversion (`converted_texel`), rows
/// and eye constant attributes (4 ULP of interpolation), so their boxes are made once for a
/// whole grid.
pub struct DirectionCheck {
    format: NormalFormat,
    /// The texel's conversion slack (`Conversion::slack`).
    slack: (f64, f64),
    rows: [[f64; 3]; 3],
    e: [f64; 3],
    rows_iv: [Iv3; 3],
    e_iv: Iv3,
}

impl DirectionCheck {
    /// The check for one texel, texel format, texel-matrix rows and eye vector.
    pub fn new(
        format: NormalFormat,
        rows: [[f64; 3]; 3],
        e: [f64; 3],
        conversion: Conversion,
    ) -> Self {
        Self {
            format,
            slack: conversion.slack(format),
            rows,
            e,
            rows_iv: rows.map(|r| r.map(|c| Iv::point(c).round(4.0, FP32))),
            e_iv: e.map(|c| Iv::point(c).round(4.0, FP32)),
        }
    }

    /// The observed angle between the GPU's R and the truth at `texel`, and the allowed angle
    /// in `bound_form`.
    pub fn check(&self, texel: [f64; 4], bound_form: ReflectForm, gpu: [f64; 3]) -> (f64, f64) {
        if let Some(check) = self.defined_check(gpu) {
            return check;
        }
        let t = [0, 1, 2].map(|k| converted_texel(texel[k], self.slack));
        let n_iv = decode_box(self.format, t);
        let dots = self.rows_iv.map(|r| dot(r, n_iv, FP32));
        let truth = self.truth_at(texel);
        let bound = angle_bound(reflect_box(bound_form, dots, self.e_iv), truth);
        (angle(gpu, truth), bound)
    }

    /// The exact R of the division form (f64) at `texel`, decoded exactly.
    pub fn truth_at(&self, texel: [f64; 4]) -> [f64; 3] {
        self.truth(stages::decode_normal::<f64>(self.format, texel))
    }

    /// The exact R of the division form (f64) at the decoded normal `n`.
    #[inline(always)]
    fn truth(&self, n: [f64; 3]) -> [f64; 3] {
        let row = |r: [f64; 3]| r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
        let n_prime = [row(self.rows[0]), row(self.rows[1]), row(self.rows[2])];
        stages::reflect_by_form(ReflectForm::Division, n_prime, self.e)
    }

    /// `check` at `LANES` pixels, with the same bits.
    pub fn check_lanes(
        &self,
        texels: &[[f64; 4]; LANES],
        bound_form: ReflectForm,
        gpu: &[[f64; 3]; LANES],
    ) -> [(f64, f64); LANES] {
        if self.inputs_fix_r() {
            return std::array::from_fn(|i| self.check(texels[i], bound_form, gpu[i]));
        }
        checked_lanes(self, texels, bound_form, gpu)
    }

    /// The texels' boxes after decoding, and the truth at each.
    #[inline(always)]
    fn decode_lanes(&self, format: NormalFormat, texels: &[[f64; 4]; LANES]) -> (Ivs3, [Lane; 3]) {
        let texel = lane3(
            #[inline(always)]
            |i| [texels[i][0], texels[i][1], texels[i][2]],
        );
        let t = ivs3(
            #[inline(always)]
            |i| {
                let convert = |c: f64| converted_texel(c, self.slack);
                [
                    convert(texel[0][i]),
                    convert(texel[1][i]),
                    convert(texel[2][i]),
                ]
            },
        );
        let n_iv = ivs3(
            #[inline(always)]
            |i| decode_box(format, iv_at3(&t, i)),
        );
        let n = lane3(
            #[inline(always)]
            |i| {
                let [x, y, z] = at3(&texel, i);
                stages::decode_normal::<f64>(format, [x, y, z, 0.0])
            },
        );
        let truth = lane3(
            #[inline(always)]
            |i| self.truth(at3(&n, i)),
        );
        (n_iv, truth)
    }

    /// R's box in `form` from the dots' boxes, and its least cosine to the truth.
    #[inline(always)]
    fn least_cosine_lanes(&self, form: ReflectForm, dots: &Ivs3, truth: &[Lane; 3]) -> Lane {
        let r = ivs3(
            #[inline(always)]
            |i| reflect_box(form, iv_at3(dots, i), self.e_iv),
        );
        lane(
            #[inline(always)]
            |i| least_cosine(iv_at3(&r, i), at3(truth, i)),
        )
    }

    /// Where the inputs fix R exactly, whatever the arithmetic: with E = 0 every formulation
    /// computes R = 0 (or NaN), which the guard turns into -Z; with zero texel-matrix rows N'
    /// is exactly 0, so R = k 0 - E = -E for any finite k and NaN otherwise, which the guard
    /// also turns into -E. The interval bound cannot see either (it allows any direction around
    /// a zero divisor), so these inputs are held to the defined value: -Z exactly, or -E within
    /// E's own rounding (glsl/include/texture_shader.glsl, docs/error-bounds.md).
    fn defined_check(&self, gpu: [f64; 3]) -> Option<(f64, f64)> {
        if !self.inputs_fix_r() {
            return None;
        }
        if self.e.iter().all(|c| *c == 0.0) {
            let minus_z = [0.0, 0.0, -1.0];
            return Some((angle(gpu, minus_z), 0.0));
        }
        let minus_e = self.e.map(|c| -c);
        let box_ = self.e_iv.map(|c| Iv::new(-c.hi, -c.lo));
        Some((angle(gpu, minus_e), angle_bound(box_, minus_e)))
    }

    /// A zero eye or zero rows (`defined_check`).
    fn inputs_fix_r(&self) -> bool {
        let zero = |v: &[f64; 3]| v.iter().all(|c| *c == 0.0);
        zero(&self.e) || self.rows.iter().all(zero)
    }
}

/// `DirectionCheck::check_lanes` past the defined inputs, compiled for AVX2 and SSE4.1 beside
/// the baseline and picked at run time (multiversion): four lanes to a register instead of
/// two. FMA is allowed but changes nothing here: Rust never fuses a multiply and an add.
#[multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn checked_lanes(
    check: &DirectionCheck,
    texels: &[[f64; 4]; LANES],
    bound_form: ReflectForm,
    gpu: &[[f64; 3]; LANES],
) -> [(f64, f64); LANES] {
    // Each format and formulation is a constant in its own copy of the steps, so no lane
    // loop holds a branch on them.
    use NormalFormat as N;
    use ReflectForm as F;
    let (n_iv, truth) = match check.format {
        N::Rgb8 => check.decode_lanes(N::Rgb8, texels),
        N::Hilo8 => check.decode_lanes(N::Hilo8, texels),
        N::Hilo16 => check.decode_lanes(N::Hilo16, texels),
        N::Rgba16f => check.decode_lanes(N::Rgba16f, texels),
    };
    let dots = ivs3(
        #[inline(always)]
        |i| {
            let n = iv_at3(&n_iv, i);
            let [a, b, c] = check.rows_iv;
            [dot(a, n, FP32), dot(b, n, FP32), dot(c, n, FP32)]
        },
    );
    let least = match bound_form {
        F::Division => check.least_cosine_lanes(F::Division, &dots, &truth),
        F::Normalize => check.least_cosine_lanes(F::Normalize, &dots, &truth),
        F::DivisionFree => check.least_cosine_lanes(F::DivisionFree, &dots, &truth),
        F::Fp16 => check.least_cosine_lanes(F::Fp16, &dots, &truth),
    };
    let observed = lane(
        #[inline(always)]
        |i| cosine(gpu[i], at3(&truth, i)),
    );
    std::array::from_fn(|i| (observed[i].clamp(-1.0, 1.0).acos(), widest_angle(least[i])))
}
