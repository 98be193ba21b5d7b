//! The fp16 formulation's arithmetic by the spec's half-precision column: conversions, adds
//! and multiplies correctly rounded in fp16 (either neighbour), OpFDiv within 2.5 ULP.

use half::f16;
use model::freedoms::{FreedomId as Row, DIVISION_ULPS};

use crate::choice::Chooser;

fn next(h: f16, upward: bool) -> f16 {
    if h.is_nan() || (h.is_infinite() && (h > f16::ZERO) == upward) {
        return h;
    }
    if h == f16::ZERO || h == f16::NEG_ZERO {
        let tiny = f16::from_bits(1);
        return if upward { tiny } else { -tiny };
    }
    let bits = h.to_bits();
    let away = (h > f16::ZERO) == upward;
    f16::from_bits(if away { bits + 1 } else { bits - 1 })
}

/// The least fp16 >= x, or the greatest <= x, or the nearest (lean 0).
fn directed(x: f64, lean: f64) -> f16 {
    let r = f16::from_f64(x);
    if !x.is_finite() || r.is_infinite() {
        return r;
    }
    if lean < 0.0 && r.to_f64() > x {
        next(r, false)
    } else if lean > 0.0 && r.to_f64() < x {
        next(r, true)
    } else {
        r
    }
}

/// fp16 arithmetic of one stream.
pub struct Half<'c> {
    /// The choices.
    pub ch: &'c mut Chooser,
}

impl Half<'_> {
    /// An exact value correctly rounded to fp16.
    pub fn round(&mut self, x: f64) -> f16 {
        let lean = self.ch.lean(Row::HalfPrecision);
        directed(x, lean)
    }

    /// OpFAdd in fp16.
    pub fn add(&mut self, a: f16, b: f16) -> f16 {
        self.round(a.to_f64() + b.to_f64())
    }

    /// OpFSub in fp16.
    pub fn sub(&mut self, a: f16, b: f16) -> f16 {
        self.round(a.to_f64() - b.to_f64())
    }

    /// OpFMul in fp16.
    pub fn mul(&mut self, a: f16, b: f16) -> f16 {
        self.round(a.to_f64() * b.to_f64())
    }

    /// a * b + c, contracted where the stream chooses.
    pub fn mul_add(&mut self, a: f16, b: f16, c: f16) -> f16 {
        if self.ch.pick(Row::Contraction, 2) == 1 {
            self.round(a.to_f64() * b.to_f64() + c.to_f64())
        } else {
            let p = self.mul(a, b);
            self.add(p, c)
        }
    }

    /// OpFDiv in fp16: within 2.5 ULP of fp16.
    pub fn div(&mut self, a: f16, b: f16) -> f16 {
        let q = a.to_f64() / b.to_f64();
        if !q.is_finite() {
            return f16::from_f64(q);
        }
        let lean = self.ch.lean(Row::Division);
        let spacing = {
            let m = q.abs().max(f16::MIN_POSITIVE.to_f64());
            2f64.powi(m.log2().floor() as i32 - 10)
        };
        let target = q + lean * DIVISION_ULPS * spacing;
        if lean < 0.0 {
            directed(target, 1.0)
        } else if lean > 0.0 {
            directed(target, -1.0)
        } else {
            f16::from_f64(q)
        }
    }

    /// dot of two fp16 3-vectors in any order.
    pub fn dot3(&mut self, a: [f16; 3], b: [f16; 3]) -> f16 {
        let [i, j, k] = [[0, 1, 2], [1, 2, 0], [0, 2, 1]][self.ch.pick(Row::Reassociation, 3)];
        let first = self.mul(a[i], b[i]);
        let pair = self.mul_add(a[j], b[j], first);
        self.mul_add(a[k], b[k], pair)
    }
}
