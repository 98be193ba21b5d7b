//! Implicit LOD: the interval of λ the spec allows a lookup at one pixel, from the lookup's
//! coordinates at the four pixels of its 2 x 2 quad, and the mip levels that interval may read.
//! docs/error-bounds.md ("Implicit LOD") has the derivation; the sections cited are Vulkan's.
//!
//! What is left open, and so enclosed here:
//! - the derivatives: implicit-LOD lookups use fine or coarse ones ("Derivative Operations"),
//!   so dx is either row's difference and dy either column's;
//! - the scale factor: ρx may be any f with max(|mux|, |mvx|) <= f <= √2 (|mux| + |mvx|)
//!   ("Scale Factor Operation");
//! - λ itself: "computed with mipmapPrecisionBits of accuracy";
//! - a cube lookup's face: the derivative transformation ("Cube Map Derivative
//!   Transformation") uses a face, and a quad whose R crosses an edge may use any of its
//!   pixels' faces.
//!
//! Every coordinate arrives as an interval that already holds whatever an implementation may
//! compute for it at that pixel, so the differences enclose the derivatives too.

use std::ops::RangeInclusive;

use super::interval::{Iv, Iv3, FP32};
use super::sample;
use super::MipMode;

/// One value per pixel of a quad, [row][column]: (x0, y0), (x0 + 1, y0) above (x0, y0 + 1),
/// (x0 + 1, y0 + 1), with x0 and y0 even.
pub type Quad<T> = [[T; 2]; 2];

/// The quad's pixel coordinates for the pixel (x, y).
pub fn quad_of(x: u32, y: u32) -> Quad<(u32, u32)> {
    let (x0, y0) = (x & !1, y & !1);
    [[(x0, y0), (x0 + 1, y0)], [(x0, y0 + 1), (x0 + 1, y0 + 1)]]
}

/// d/dx and d/dy of one component over the quad: either row's difference for x and either
/// column's for y, so both fine and coarse derivatives lie inside.
pub fn derivatives(q: &Quad<Iv>) -> (Iv, Iv) {
    let dx = q[0][1].sub(q[0][0], FP32).hull(q[1][1].sub(q[1][0], FP32));
    let dy = q[1][0].sub(q[0][0], FP32).hull(q[1][1].sub(q[0][1], FP32));
    (dx, dy)
}

/// The smallest and largest |v| over an interval.
fn magnitude(v: Iv) -> (f64, f64) {
    if v.lo.is_nan() || v.hi.is_nan() {
        return (0.0, f64::INFINITY);
    }
    let hi = v.lo.abs().max(v.hi.abs());
    let lo = if v.contains_zero() {
        0.0
    } else {
        v.lo.abs().min(v.hi.abs())
    };
    (lo, hi)
}

/// λ before bias and clamping, log2(ρmax), over every scale factor the spec allows for the
/// texel-space derivatives (mux, mvx) along x and (muy, mvy) along y, widened by
/// 2^-mipmap_bits. NaN-free: an unbounded derivative gives +inf.
pub fn lambda(mx: [Iv; 2], my: [Iv; 2], mipmap_bits: u32) -> Iv {
    let [ux, vx, uy, vy] = [mx[0], mx[1], my[0], my[1]].map(magnitude);
    let rho_lo = ux.0.max(vx.0).max(uy.0).max(vy.0);
    let rho_hi = std::f64::consts::SQRT_2 * (ux.1 + vx.1).max(uy.1 + vy.1);
    let slack = 2f64.powi(-(mipmap_bits as i32));
    let log = |v: f64, otherwise: f64| if v.is_nan() { otherwise } else { v.log2() };
    Iv {
        lo: log(rho_lo, f64::NEG_INFINITY) - slack,
        hi: log(rho_hi, f64::INFINITY) + slack,
    }
}

/// The derivatives of a lookup's coordinates over the quad, each component's hull over every
/// quad in `quads` (one per way the quad's earlier stages may have read their levels).
pub fn quad_derivatives<const N: usize>(quads: &[Quad<[Iv; N]>]) -> ([Iv; N], [Iv; N]) {
    let mut dx = [Iv::EVERYTHING; N];
    let mut dy = [Iv::EVERYTHING; N];
    for (i, q) in quads.iter().enumerate() {
        for k in 0..N {
            let (x, y) = derivatives(&q.map(|row| row.map(|c| c[k])));
            (dx[k], dy[k]) = if i == 0 {
                (x, y)
            } else {
                (dx[k].hull(x), dy[k].hull(y))
            };
        }
    }
    (dx, dy)
}

/// λ of a 2D lookup of a `width` x `height` base level from the derivatives of (s, t).
pub fn lambda_2d(dx: [Iv; 2], dy: [Iv; 2], width: u32, height: u32, mipmap_bits: u32) -> Iv {
    let (w, h) = (Iv::point(f64::from(width)), Iv::point(f64::from(height)));
    let mx = [dx[0].mul(w, FP32), dx[1].mul(h, FP32)];
    let my = [dy[0].mul(w, FP32), dy[1].mul(h, FP32)];
    lambda(mx, my, mipmap_bits)
}

/// (sc, tc, rc) of an interval direction on `face`, with rc the major component signed so it
/// is positive on the face's side (the table of "Cube Map Face Selection"), linear in r.
fn face_linear(face: usize, r: Iv3) -> (Iv, Iv, Iv) {
    let neg = |v: Iv| Iv {
        lo: -v.hi,
        hi: -v.lo,
    };
    let [x, y, z] = r;
    match face {
        0 => (neg(z), neg(y), x),
        1 => (z, neg(y), neg(x)),
        2 => (x, z, y),
        3 => (x, neg(z), neg(y)),
        4 => (x, neg(y), z),
        _ => (neg(x), neg(y), neg(z)),
    }
}

/// ∂s_face = (|rc| ∂sc - sc ∂rc) / (2 rc²), "Cube Map Derivative Transformation".
fn face_derivative(c: Iv, rc: Iv, dc: Iv, drc: Iv) -> Iv {
    let num = rc.mul(dc, FP32).sub(c.mul(drc, FP32), FP32);
    let den = rc.square(FP32).mul(Iv::point(2.0), FP32);
    if den.lo <= 0.0 {
        return Iv::EVERYTHING;
    }
    num.div(den, FP32)
}

/// λ of a cube lookup of a `size` base face, from the derivatives of R and R's box at the
/// pixel itself: the hull over every face in `faces` (the faces any of the quad's directions
/// may select), each face's derivative transformation taken at the pixel's own R.
pub fn lambda_cube(dx: Iv3, dy: Iv3, r: Iv3, faces: &[usize], size: u32, mipmap_bits: u32) -> Iv {
    let n = Iv::point(f64::from(size));
    let mut out: Option<Iv> = None;
    for &face in faces {
        let (sc, tc, rc) = face_linear(face, r);
        let (dsx, dtx, drx) = face_linear(face, dx);
        let (dsy, dty, dry) = face_linear(face, dy);
        let mx = [
            face_derivative(sc, rc, dsx, drx),
            face_derivative(tc, rc, dtx, drx),
        ];
        let my = [
            face_derivative(sc, rc, dsy, dry),
            face_derivative(tc, rc, dty, dry),
        ];
        let l = lambda(
            mx.map(|m| m.mul(n, FP32)),
            my.map(|m| m.mul(n, FP32)),
            mipmap_bits,
        );
        out = Some(out.map_or(l, |o| o.hull(l)));
    }
    out.unwrap_or(Iv::EVERYTHING)
}

/// Every face a direction in one of the boxes may select.
pub fn faces_of(boxes: impl IntoIterator<Item = Iv3>, relative_error: f64) -> Vec<usize> {
    let mut faces: Vec<usize> = Vec::new();
    for b in boxes {
        if b.iter().all(|c| c.contains_zero()) {
            return (0..6).collect();
        }
        let corners = super::interval::corners(b);
        // A point's eight corners are one direction.
        let distinct = if b.iter().all(|c| c.lo == c.hi) { 1 } else { 8 };
        for &corner in &corners[..distinct] {
            for f in sample::candidate_faces(corner, relative_error) {
                if !faces.contains(&f) {
                    faces.push(f);
                }
            }
        }
    }
    faces
}

/// The range of the image level d' = clamp(λ, 0, q) on a chain of `levels` levels; an
/// unknown (NaN) end reaches the chain's end on its side.
pub fn image_level(lambda: Iv, levels: usize) -> (f64, f64) {
    let q = levels.saturating_sub(1) as f64;
    let clamp = |v: f64, otherwise: f64| {
        if v.is_nan() {
            otherwise
        } else {
            v.clamp(0.0, q)
        }
    };
    (clamp(lambda.lo, 0.0), clamp(lambda.hi, q))
}

/// The levels a lookup with λ in `lambda` may read from a chain of `levels` levels
/// ("Image Level(s) Selection", with level_base = 0 and no bias): d' = clamp(λ, 0, q); LINEAR
/// reads floor(d') and, where δ > 0, the level above; NEAREST either rounding the spec allows.
pub fn levels(lambda: Iv, levels: usize, mode: MipMode) -> RangeInclusive<usize> {
    let q = levels.saturating_sub(1) as f64;
    let (lo, hi) = image_level(lambda, levels);
    let (first, last) = match mode {
        // A whole d' (clamped at 0 or q, say) gives δ = 0: the level above has no weight.
        MipMode::Linear => (lo.floor(), hi.ceil().min(q)),
        MipMode::Nearest => (
            ((lo + 0.5).ceil() - 1.0).max(0.0),
            (hi + 0.5).floor().min(q),
        ),
    };
    first as usize..=last as usize
}
