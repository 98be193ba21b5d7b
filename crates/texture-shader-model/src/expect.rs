//! What a conformant implementation may produce at a pixel (`Expect`), and how a lookup's
//! per-level colour ranges become those outcomes when it reads a mip chain (Vulkan "Texel
//! Mipmap Filtering", "Image Level(s) Selection").

use super::interval::Iv;
use super::MipMode;

/// A colour range a conformant implementation may produce at a pixel, or anything.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Expect {
    /// Each channel in [lo, hi].
    Range {
        /// The least value of each channel.
        lo: [f64; 4],
        /// The greatest value of each channel.
        hi: [f64; 4],
    },
    /// A LINEAR mipmap blend (1 - δ) a + δ b of two levels' colours, a in [a_lo, a_hi] and b
    /// in [b_lo, b_hi], with one δ in `delta` for every channel.
    Blend {
        /// The least colour of the first level.
        a_lo: [f64; 4],
        /// The greatest colour of the first level.
        a_hi: [f64; 4],
        /// The least colour of the second level.
        b_lo: [f64; 4],
        /// The greatest colour of the second level.
        b_hi: [f64; 4],
        /// The range of the blend weight δ.
        delta: [f64; 2],
    },
    /// Any colour: the spec leaves the outcome open (a seamless cube corner texel).
    Any,
}

/// One level's colour range at a pixel; `corner` when its footprint needed a cube corner
/// texel, which the spec leaves open.
#[derive(Clone, Copy, Debug)]
pub struct LevelRange {
    pub lo: [f64; 4],
    pub hi: [f64; 4],
    pub corner: bool,
}

impl Expect {
    /// Whether `res` (UNORM8) is this outcome, each channel within `tol` steps of it after
    /// either rounding of the ends (as `compare::within`).
    pub fn accepts(&self, res: [u8; 4], tol: u8) -> bool {
        let v = |c: usize| f64::from(res[c]);
        let t = f64::from(tol);
        match *self {
            Expect::Any => true,
            Expect::Range { lo, hi } => (0..4).all(|c| {
                v(c) >= (lo[c] * 255.0).round() - t && v(c) <= (hi[c] * 255.0).round() + t
            }),
            Expect::Blend {
                a_lo,
                a_hi,
                b_lo,
                b_hi,
                delta,
            } => {
                // Each channel's condition holds on an interval of δ (its ends are linear in
                // δ): intersect them. round(x) <= v + t exactly when x < v + t + 1/2.
                let mut d = Iv::new(delta[0], delta[1]);
                for c in 0..4 {
                    let below = at_most(a_lo[c] * 255.0, b_lo[c] * 255.0, v(c) + t + 0.5);
                    let above = at_most(-a_hi[c] * 255.0, -b_hi[c] * 255.0, -(v(c) - t - 0.5));
                    d = intersect(intersect(d, below), above);
                    if d.lo > d.hi {
                        return false;
                    }
                }
                true
            }
        }
    }
}

/// The δ in [0, 1] with (1 - δ) f0 + δ f1 <= bound; empty as lo > hi.
fn at_most(f0: f64, f1: f64, bound: f64) -> Iv {
    let slope = f1 - f0;
    if slope == 0.0 {
        return if f0 <= bound {
            Iv::new(0.0, 1.0)
        } else {
            Iv { lo: 1.0, hi: 0.0 }
        };
    }
    let cross = (bound - f0) / slope;
    if slope > 0.0 {
        Iv {
            lo: 0.0,
            hi: cross.min(1.0),
        }
    } else {
        Iv {
            lo: cross.max(0.0),
            hi: 1.0,
        }
    }
}

fn intersect(a: Iv, b: Iv) -> Iv {
    Iv {
        lo: a.lo.max(b.lo),
        hi: a.hi.min(b.hi),
    }
}

/// The outcomes of a lookup whose levels `first..` have the colour ranges `ranges`, with λ in
/// `lambda`, on a chain of `levels` levels. One level: its range, or anything where it needed
/// a corner texel (as before mipmaps). Several: a corner level may hold any UNORM colour, and
/// NEAREST gives each level's range; LINEAR each pair (d, d + 1) blended with the δ that
/// d' = clamp(λ, 0, q) allows, widened by the quantisation of δ to `mipmap_bits`.
pub fn mip_outcomes(
    ranges: &[LevelRange],
    first: usize,
    levels: usize,
    lambda: Iv,
    mode: MipMode,
    mipmap_bits: u32,
) -> Vec<Expect> {
    if levels <= 1 {
        let r = ranges[0];
        return vec![if r.corner {
            Expect::Any
        } else {
            Expect::Range { lo: r.lo, hi: r.hi }
        }];
    }
    let level = |k: usize| {
        let r = ranges[k - first];
        if r.corner {
            ([0.0; 4], [1.0; 4])
        } else {
            (r.lo, r.hi)
        }
    };
    let last = first + ranges.len() - 1;
    if mode == MipMode::Nearest {
        return (first..=last)
            .map(|k| {
                let (lo, hi) = level(k);
                Expect::Range { lo, hi }
            })
            .collect();
    }
    let (d_lo, d_hi) = super::lod::image_level(lambda, levels);
    let quantum = 2f64.powi(-(mipmap_bits as i32));
    let mut out = Vec::new();
    for d in first..=last {
        let (a_lo, a_hi) = level(d);
        if d == last {
            // d' at the top of the span: this level alone (δ = 0, or d = q).
            if d_hi >= d as f64 {
                out.push(Expect::Range { lo: a_lo, hi: a_hi });
            }
            continue;
        }
        let (b_lo, b_hi) = level(d + 1);
        let delta = [
            (d_lo - d as f64 - quantum).clamp(0.0, 1.0),
            (d_hi - d as f64 + quantum).clamp(0.0, 1.0),
        ];
        out.push(Expect::Blend {
            a_lo,
            a_hi,
            b_lo,
            b_hi,
            delta,
        });
    }
    out
}
