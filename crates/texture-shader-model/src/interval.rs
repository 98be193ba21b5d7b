//! Interval arithmetic with the spec's rounding bounds, to enclose every value a conformant
//! implementation may compute at a stage (docs/error-bounds.md has the derivation).
//!
//! The operations are `inline(always)` and the three-vector ones written out, not `map`ped (an
//! array's `map` kept its closure a call): the sweeps' lane-wise check (`super::direction`)
//! calls them inside loops over lanes, which become vector code only where the whole body is in
//! view.
//!
//! Each operation is exact on the interval ends, then widened by the operation's bound from
//! Vulkan "Precision and Operation of SPIR-V Instructions": add, sub and mul correctly rounded
//! (1 ULP covers either rounding mode), OpFDiv 2.5 ULP, inversesqrt 2 ULP, sqrt inherited from
//! 1/inversesqrt (3.5 ULP with the division), dot inherited from its sum in any order. An ULP
//! is `unit` times the magnitude (2^-23 above the value for fp32, 2^-10 for fp16), and a
//! denormal may flush to zero, which adds the format's smallest normal as absolute slack.

/// The rounding unit of a float format: an ULP at magnitude m is at most `ulp * m`, plus
/// `min_normal` for flushed denormals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Format {
    /// One unit in the last place at 1.
    pub ulp: f64,
    /// The least normal magnitude (denormals below it may flush to 0).
    pub min_normal: f64,
    /// The greatest finite magnitude.
    pub max: f64,
}

/// IEEE binary32, the arithmetic of the GLSL programs.
pub const FP32: Format = Format {
    ulp: f32::EPSILON as f64,
    min_normal: f32::MIN_POSITIVE as f64,
    max: f32::MAX as f64,
};
/// IEEE binary16, the arithmetic of the `fp16` reflect formulation.
pub const FP16: Format = Format {
    ulp: 9.765625e-4,
    min_normal: 6.103515625e-5,
    max: 65504.0,
};

/// A closed interval [lo, hi] of reals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iv {
    /// The least value.
    pub lo: f64,
    /// The greatest value.
    pub hi: f64,
}

impl Iv {
    /// The interval holding only `v`.
    #[inline(always)]
    pub fn point(v: f64) -> Self {
        Self { lo: v, hi: v }
    }

    /// The interval between `a` and `b`, in either order.
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> Self {
        Self {
            lo: a.min(b),
            hi: a.max(b),
        }
    }

    /// Every real (and the infinities).
    pub const EVERYTHING: Iv = Iv {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// The least interval holding both.
    #[inline(always)]
    pub fn hull(self, o: Iv) -> Iv {
        Iv {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Whether `v` is in the interval.
    pub fn contains(self, v: f64) -> bool {
        v >= self.lo && v <= self.hi
    }

    /// Whether 0 is in the interval.
    #[inline(always)]
    pub fn contains_zero(self) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0
    }

    #[inline(always)]
    fn magnitude(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Widened by `ulps` ULPs of `f` at the interval's magnitude; past the format's range the
    /// result may be infinite.
    #[inline(always)]
    pub fn round(self, ulps: f64, f: Format) -> Iv {
        let slack = ulps * f.ulp * self.magnitude() + f.min_normal;
        let out = Iv {
            lo: self.lo - slack,
            hi: self.hi + slack,
        };
        if out.hi > f.max || out.lo < -f.max {
            Iv {
                lo: if out.lo < -f.max {
                    f64::NEG_INFINITY
                } else {
                    out.lo
                },
                hi: if out.hi > f.max {
                    f64::INFINITY
                } else {
                    out.hi
                },
            }
        } else {
            out
        }
    }

    /// The sum, rounded outward as format `f` may round it.
    #[inline(always)]
    pub fn add(self, o: Iv, f: Format) -> Iv {
        Iv {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
        }
        .round(1.0, f)
    }

    /// The difference, rounded outward as format `f` may round it.
    #[inline(always)]
    pub fn sub(self, o: Iv, f: Format) -> Iv {
        Iv {
            lo: self.lo - o.hi,
            hi: self.hi - o.lo,
        }
        .round(1.0, f)
    }

    #[inline(always)]
    fn mul_exact(self, o: Iv) -> Iv {
        // 0 * inf is NaN; the product of a zero end with anything is 0 here. Written out (the
        // sweeps call this for every one of 2^25 pixels), in the fold's order.
        let fix = |v: f64| if v.is_nan() { 0.0 } else { v };
        let c = [
            fix(self.lo * o.lo),
            fix(self.lo * o.hi),
            fix(self.hi * o.lo),
            fix(self.hi * o.hi),
        ];
        Iv {
            lo: f64::INFINITY.min(c[0]).min(c[1]).min(c[2]).min(c[3]),
            hi: f64::NEG_INFINITY.max(c[0]).max(c[1]).max(c[2]).max(c[3]),
        }
    }

    /// The product, rounded outward as format `f` may round it.
    #[inline(always)]
    pub fn mul(self, o: Iv, f: Format) -> Iv {
        self.mul_exact(o).round(1.0, f)
    }

    /// x * x, which is never negative (tighter than mul for an interval around 0).
    #[inline(always)]
    pub fn square(self, f: Format) -> Iv {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        let lo = if self.contains_zero() { 0.0 } else { a.min(b) };
        Iv { lo, hi: a.max(b) }.round(1.0, f)
    }

    /// OpFDiv, 2.5 ULP; a divisor interval that reaches 0 gives everything (the bound holds
    /// only for |y| in [2^-126, 2^126], and the guard takes over at 0).
    #[inline(always)]
    pub fn div(self, o: Iv, f: Format) -> Iv {
        if o.lo <= f.min_normal && o.hi >= -f.min_normal {
            return Iv::EVERYTHING;
        }
        let inv = Iv::new(1.0 / o.lo, 1.0 / o.hi);
        self.mul_exact(inv).round(2.5, f)
    }

    /// sqrt of max(0, x), inherited from 1/inversesqrt: 2 ULP + 2.5 ULP, rounded up to 5.
    #[inline(always)]
    pub fn sqrt_clamped(self, f: Format) -> Iv {
        Iv {
            lo: self.lo.max(0.0).sqrt(),
            hi: self.hi.max(0.0).sqrt(),
        }
        .round(5.0, f)
    }

    /// inversesqrt, 2 ULP.
    #[inline(always)]
    pub fn inverse_sqrt(self, f: Format) -> Iv {
        if self.lo <= f.min_normal {
            return Iv::EVERYTHING;
        }
        Iv {
            lo: 1.0 / self.hi.sqrt(),
            hi: 1.0 / self.lo.sqrt(),
        }
        .round(2.0, f)
    }

    /// The format's rounding of an input (a conversion, correctly rounded).
    #[inline(always)]
    pub fn convert(self, f: Format) -> Iv {
        self.round(1.0, f)
    }
}

/// A box: one interval per component of a 3-vector.
pub type Iv3 = [Iv; 3];

/// OpDot in any summation order: the exact sum of the products, widened by 3 ULPs of the sum
/// of their magnitudes (|fl(dot) - dot| <= 3 u sum |a_i b_i| for three terms in any order, each
/// product and partial sum rounded once).
#[inline(always)]
pub fn dot(a: Iv3, b: Iv3, f: Format) -> Iv {
    let p = [
        a[0].mul_exact(b[0]),
        a[1].mul_exact(b[1]),
        a[2].mul_exact(b[2]),
    ];
    let sum = Iv {
        lo: p[0].lo + p[1].lo + p[2].lo,
        hi: p[0].hi + p[1].hi + p[2].hi,
    };
    let mag = p[0].magnitude() + p[1].magnitude() + p[2].magnitude();
    // A product or a partial sum past the format's range is infinite in some order, whatever
    // the whole sum is (fp16's 65504 is near: the fp16 formulation's N'.E meets it).
    if mag > f.max {
        return Iv::EVERYTHING;
    }
    let slack = 3.0 * f.ulp * mag + 3.0 * f.min_normal;
    let out = Iv {
        lo: sum.lo - slack,
        hi: sum.hi + slack,
    };
    if out.hi > f.max || out.lo < -f.max {
        out.round(0.0, f)
    } else {
        out
    }
}

/// An n-term dot product in any summation order (a matrix row times a vector): the exact sum,
/// widened by n ULPs of the sum of the products' magnitudes (each product and each of the
/// n - 1 partial sums rounded once, each partial sum at most that sum).
pub fn dot_any(a: &[Iv], b: &[Iv], f: Format) -> Iv {
    let (mut lo, mut hi, mut mag) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let p = x.mul_exact(*y);
        (lo, hi, mag) = (lo + p.lo, hi + p.hi, mag + p.magnitude());
    }
    let n = a.len() as f64;
    if mag > f.max {
        return Iv::EVERYTHING;
    }
    let slack = n * f.ulp * mag + n * f.min_normal;
    Iv {
        lo: lo - slack,
        hi: hi + slack,
    }
    .round(0.0, f)
}

/// x . x as a sum of squares (never negative), any order.
#[inline(always)]
pub fn dot_self(a: Iv3, f: Format) -> Iv {
    const EXACT: Format = Format {
        ulp: 0.0,
        min_normal: 0.0,
        max: f64::INFINITY,
    };
    // The squares' ends are never negative, so this is `Sum`'s fold from -0.0 bit for bit.
    let p = [a[0].square(EXACT), a[1].square(EXACT), a[2].square(EXACT)];
    let lo = p[0].lo + p[1].lo + p[2].lo;
    let hi = p[0].hi + p[1].hi + p[2].hi;
    let slack = 3.0 * f.ulp * hi + 3.0 * f.min_normal;
    Iv {
        lo: (lo - slack).max(0.0),
        hi: hi + slack,
    }
    .round(0.0, f)
}

/// Each component times `k`, rounded outward in format `f`.
#[inline(always)]
pub fn scale(v: Iv3, k: Iv, f: Format) -> Iv3 {
    [v[0].mul(k, f), v[1].mul(k, f), v[2].mul(k, f)]
}

/// The componentwise difference, rounded outward in format `f`.
#[inline(always)]
pub fn sub3(a: Iv3, b: Iv3, f: Format) -> Iv3 {
    [a[0].sub(b[0], f), a[1].sub(b[1], f), a[2].sub(b[2], f)]
}

/// The least box holding both.
#[inline(always)]
pub fn hull3(a: Iv3, b: Iv3) -> Iv3 {
    [a[0].hull(b[0]), a[1].hull(b[1]), a[2].hull(b[2])]
}

/// The 8 corners of a box.
#[inline(always)]
pub fn corners(b: Iv3) -> [[f64; 3]; 8] {
    let ([x0, x1], [y0, y1], [z0, z1]) =
        ([b[0].lo, b[0].hi], [b[1].lo, b[1].hi], [b[2].lo, b[2].hi]);
    // Corner c takes the high end of axis k where bit k of c is set.
    [
        [x0, y0, z0],
        [x1, y0, z0],
        [x0, y1, z0],
        [x1, y1, z0],
        [x0, y0, z1],
        [x1, y0, z1],
        [x0, y1, z1],
        [x1, y1, z1],
    ]
}
