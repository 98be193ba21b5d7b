//! Implicit LOD written from "Derivative Operations", "Scale Factor Operation", "LOD
//! Operation" and "Cube Map Derivative Transformation": quad differences, fine or coarse for
//! the whole draw; a scale factor of this implementation's own between the spec's bounds; λ
//! within mipmapPrecisionBits; a cube's transformation at the pixel's own R.

use model::freedoms::{FreedomId as Row, MINIMUM_PRECISION_BITS};

use crate::arith::Arith;
use crate::choice::{Chooser, Seed};
use crate::cube::{components, TieRule};

/// One value per pixel of a quad, [row][column].
pub type Quad<T> = [[T; 2]; 2];

/// How this implementation differentiates and measures a footprint, fixed for a draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LodRule {
    /// Fine derivatives (each pixel's own row and column) or coarse (the quad's first).
    pub fine: bool,
    /// ρx from (mux, mvx): 0 the length, 1 the larger, 2 the sum, 3 √2 times the sum.
    pub scale: usize,
}

impl LodRule {
    /// The rule of a seed's implementation.
    pub fn of(seed: Seed, rows: u64) -> Self {
        Self {
            fine: Chooser::per_draw(seed, rows, Row::Derivatives, 0, 2) == 0,
            scale: Chooser::per_draw(seed, rows, Row::ScaleFactor, 0, 4),
        }
    }
}

/// d/dx and d/dy at the pixel (row, col) of a quad's values, in fp32.
pub fn derivatives<const N: usize>(
    a: &mut Arith,
    rule: LodRule,
    q: &Quad<[f32; N]>,
    (row, col): (usize, usize),
) -> ([f32; N], [f32; N]) {
    let (r, c) = if rule.fine { (row, col) } else { (0, 0) };
    let dx = std::array::from_fn(|k| a.sub(q[r][1][k], q[r][0][k]));
    let dy = std::array::from_fn(|k| a.sub(q[1][c][k], q[0][c][k]));
    (dx, dy)
}

/// ρx of texel-space (mu, mv) by the rule's function.
fn scale_factor(rule: LodRule, mu: f64, mv: f64) -> f64 {
    let (u, v) = (mu.abs(), mv.abs());
    match rule.scale {
        0 => u.hypot(v),
        1 => u.max(v),
        2 => u + v,
        _ => std::f64::consts::SQRT_2 * (u + v),
    }
}

/// λ = log2 ρmax within mipmapPrecisionBits (the CTS's 4 where the seed relaxes it).
fn lambda_of(a: &mut Arith, rule: LodRule, mx: [f64; 2], my: [f64; 2], bits: u32) -> f64 {
    let rho = scale_factor(rule, mx[0], mx[1]).max(scale_factor(rule, my[0], my[1]));
    let bits = if a.ch.relaxed(Row::Lod) && a.ch.pick(Row::Lod, 2) == 1 {
        bits.min(MINIMUM_PRECISION_BITS)
    } else {
        bits
    };
    let lean = a.ch.lean(Row::Lod);
    // Just inside 2^-bits: the bound is an interval of λ's accuracy.
    rho.log2() + 0.999 * lean * 2f64.powi(-(bits as i32))
}

/// A 2D lookup's λ from (s, t) derivatives and the base level's size.
pub fn lambda_2d(
    a: &mut Arith,
    rule: LodRule,
    dx: [f32; 2],
    dy: [f32; 2],
    size: (u32, u32),
    bits: u32,
) -> f64 {
    let (w, h) = (size.0 as f32, size.1 as f32);
    let mx = [a.mul(dx[0], w), a.mul(dx[1], h)].map(f64::from);
    let my = [a.mul(dy[0], w), a.mul(dy[1], h)].map(f64::from);
    lambda_of(a, rule, mx, my, bits)
}

/// A cube lookup's λ: the derivative transformation at direction `at` on its face.
#[allow(clippy::too_many_arguments)]
pub fn lambda_cube(
    a: &mut Arith,
    rule: LodRule,
    tie: TieRule,
    dx: [f32; 3],
    dy: [f32; 3],
    at: [f32; 3],
    size: u32,
    bits: u32,
) -> f64 {
    let face = tie.face(at);
    let (sc, tc, rc) = components(face, at);
    let m = rc.abs();
    // ∂rc is the derivative of |rc|: the direction's derivative with the face's sign.
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    let n = f64::from(size);
    let mut transform = |d: [f32; 3]| {
        let (ds, dt, drc) = components(face, d);
        let drc = sign * drc;
        let twice = a.mul(2.0, m);
        let den = a.mul(twice, m);
        let sd = a.mul(sc, drc);
        let td = a.mul(tc, drc);
        let us = a.mul_sub(m, ds, sd);
        let ut = a.mul_sub(m, dt, td);
        [a.div(us, den), a.div(ut, den)].map(|v| f64::from(v) * n)
    };
    let mx = transform(dx);
    let my = transform(dy);
    lambda_of(a, rule, mx, my, bits)
}
