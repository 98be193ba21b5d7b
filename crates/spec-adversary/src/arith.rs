//! fp32 arithmetic as "Precision and Operation of SPIR-V Instructions" allows it: each result
//! is one the spec permits for the exact value, chosen by the stream's `Chooser`. The exact
//! value is computed in f64, where a product of two f32s is exact and a sum is within the two
//! f32 neighbours of the exact sum, so every result here is one of those neighbours (or, for
//! OpFDiv and inversesqrt, within their ULP bounds).

use model::freedoms::{FreedomId as Row, DIVISION_ULPS, INVERSE_SQRT_ULPS};

use crate::choice::Chooser;

/// The spacing of f32s around `x` (the binade of |x|; subnormal spacing below the normals).
pub fn ulp(x: f64) -> f64 {
    let a = x.abs();
    if a < f64::from(f32::MIN_POSITIVE) {
        return 2f64.powi(-149);
    }
    2f64.powi(a.log2().floor() as i32 - 23)
}

/// The greatest f32 <= x (x finite).
pub fn down(x: f64) -> f32 {
    let r = x as f32;
    if f64::from(r) > x {
        next(r, false)
    } else {
        r
    }
}

/// The least f32 >= x (x finite).
pub fn up(x: f64) -> f32 {
    let r = x as f32;
    if f64::from(r) < x {
        next(r, true)
    } else {
        r
    }
}

/// The f32 after `r` towards +inf (`upward`) or -inf.
fn next(r: f32, upward: bool) -> f32 {
    if r.is_nan() || (r.is_infinite() && (r > 0.0) == upward) {
        return r;
    }
    if r == 0.0 {
        let tiny = f32::from_bits(1);
        return if upward { tiny } else { -tiny };
    }
    let bits = r.to_bits();
    let away = (r > 0.0) == upward;
    f32::from_bits(if away { bits + 1 } else { bits - 1 })
}

/// `x` rounded the way `lean` says: down below 0, up above, to nearest at 0.
pub fn directed(x: f64, lean: f64) -> f32 {
    if !x.is_finite() {
        return x as f32;
    }
    if lean < 0.0 {
        down(x)
    } else if lean > 0.0 {
        up(x)
    } else {
        x as f32
    }
}

/// A value within `ulps` of `x`, at `lean` of the way to the bound's end.
fn within(x: f64, ulps: f64, lean: f64) -> f32 {
    if !x.is_finite() {
        return x as f32;
    }
    let target = x + lean * ulps * ulp(x);
    if lean < 0.0 {
        up(target)
    } else if lean > 0.0 {
        down(target)
    } else {
        x as f32
    }
}

/// The arithmetic of one stream.
pub struct Arith<'c> {
    /// The choices.
    pub ch: &'c mut Chooser,
}

impl Arith<'_> {
    /// A denormal flushed to zero where the stream chooses (an operand or a result).
    pub fn flush(&mut self, x: f32) -> f32 {
        if x.is_subnormal() && self.ch.pick(Row::Denormals, 2) == 1 {
            0.0f32.copysign(x)
        } else {
            x
        }
    }

    /// The exact value `x` as a correctly rounded result: one of its two f32 neighbours.
    pub fn round(&mut self, x: f64) -> f32 {
        let lean = self.ch.lean(Row::Rounding);
        let r = directed(x, lean);
        self.flush(r)
    }

    /// OpFAdd.
    pub fn add(&mut self, a: f32, b: f32) -> f32 {
        let (a, b) = (self.flush(a), self.flush(b));
        self.round(f64::from(a) + f64::from(b))
    }

    /// OpFSub.
    pub fn sub(&mut self, a: f32, b: f32) -> f32 {
        let (a, b) = (self.flush(a), self.flush(b));
        self.round(f64::from(a) - f64::from(b))
    }

    /// OpFMul.
    pub fn mul(&mut self, a: f32, b: f32) -> f32 {
        let (a, b) = (self.flush(a), self.flush(b));
        self.round(f64::from(a) * f64::from(b))
    }

    /// a * b + c, contracted into one rounding where the stream chooses.
    pub fn mul_add(&mut self, a: f32, b: f32, c: f32) -> f32 {
        if self.ch.pick(Row::Contraction, 2) == 1 {
            let (a, b, c) = (self.flush(a), self.flush(b), self.flush(c));
            self.round(f64::from(a) * f64::from(b) + f64::from(c))
        } else {
            let p = self.mul(a, b);
            self.add(p, c)
        }
    }

    /// a * b - c, contracted where the stream chooses.
    pub fn mul_sub(&mut self, a: f32, b: f32, c: f32) -> f32 {
        self.mul_add(a, b, -c)
    }

    /// c - a * b, contracted where the stream chooses.
    pub fn sub_mul(&mut self, c: f32, a: f32, b: f32) -> f32 {
        self.mul_add(-a, b, c)
    }

    /// OpFDiv: within 2.5 ULP where |b| is in [2^-126, 2^126]; IEEE's infinities at b = 0.
    pub fn div(&mut self, a: f32, b: f32) -> f32 {
        let (a, b) = (self.flush(a), self.flush(b));
        let q = f64::from(a) / f64::from(b);
        let lean = self.ch.lean(Row::Division);
        let r = within(q, DIVISION_ULPS, lean);
        self.flush(r)
    }

    /// inversesqrt: within 2 ULP; NaN below 0, +inf at 0.
    pub fn inverse_sqrt(&mut self, x: f32) -> f32 {
        let x = self.flush(x);
        let exact = 1.0 / f64::from(x).sqrt();
        let lean = self.ch.lean(Row::InverseSqrt);
        within(exact, INVERSE_SQRT_ULPS, lean)
    }

    /// sqrt, inherited from 1.0 / inversesqrt(x): that composition, or the correctly
    /// rounded root (an implementation at least as accurate).
    pub fn sqrt(&mut self, x: f32) -> f32 {
        if self.ch.pick(Row::InverseSqrt, 2) == 1 {
            let r = self.inverse_sqrt(x);
            if r.is_infinite() {
                return 0.0;
            }
            self.div(1.0, r)
        } else {
            let x = self.flush(x);
            self.round(f64::from(x).sqrt())
        }
    }

    /// OpDot of two 3-vectors: the products summed in any order, each product and sum
    /// rounded, or contracted into the sums.
    pub fn dot3(&mut self, a: [f32; 3], b: [f32; 3]) -> f32 {
        // Which pair is summed first: (0 + 1) + 2, (1 + 2) + 0 or (0 + 2) + 1.
        let order = [[0, 1, 2], [1, 2, 0], [0, 2, 1]][self.ch.pick(Row::Reassociation, 3)];
        let [i, j, k] = order;
        let first = self.mul(a[i], b[i]);
        let pair = self.mul_add(a[j], b[j], first);
        self.mul_add(a[k], b[k], pair)
    }

    /// A 2-vector's dot product, in either order.
    pub fn dot2(&mut self, a: [f32; 2], b: [f32; 2]) -> f32 {
        let [i, j] = [[0, 1], [1, 0]][self.ch.pick(Row::Reassociation, 2)];
        let first = self.mul(a[i], b[i]);
        self.mul_add(a[j], b[j], first)
    }

    /// x * x + y * y + z * z (dot(x, x)).
    pub fn dot_self(&mut self, a: [f32; 3]) -> f32 {
        self.dot3(a, a)
    }

    /// max(a, b), exact (the spec's min/max give the correct result).
    pub fn max(&mut self, a: f32, b: f32) -> f32 {
        a.max(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directed_rounding_brackets_the_exact_value() {
        let x = 0.1f64;
        let (lo, hi) = (directed(x, -1.0), directed(x, 1.0));
        assert!(f64::from(lo) < x && x < f64::from(hi));
        assert_eq!(next(lo, true), hi);
    }

    #[test]
    fn within_stays_within_its_ulps() {
        for x in [1.0f64, 1.0 + 1e-7, 3.7, -0.3, 1e-30] {
            for lean in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                let r = f64::from(within(x, 2.5, lean));
                assert!((r - x).abs() <= 2.5 * ulp(x), "{x} {lean} {r}");
            }
        }
        let far = f64::from(within(1.5, 2.5, 1.0));
        assert!(far - 1.5 > 1.5 * ulp(1.5), "the high end is reached: {far}");
    }
}
