//! 2D sampling written from "Texel Filtering", "Wrapping Operation" and "Texel Mipmap
//! Filtering": the texel coordinates in fp32, the filter weights snapped to
//! subTexelPrecisionBits either way, the blend within the filter arithmetic's bound, and the
//! level of a chain chosen from λ.

use model::freedoms::{relaxed_filter, FreedomId as Row, FILTER_STEPS, MINIMUM_PRECISION_BITS};
use model::sample::Wrap;
use model::texture::{TexelFormat, Texture2d};
use model::{Filter, MipMode};

use crate::arith::{directed, Arith};
use crate::texel::{channels, converted, exact_2d, step};

/// The texel index `i` addresses along an axis of `n` texels, or `None` for the border.
pub fn wrap_index(wrap: Wrap, i: i64, n: u32) -> Option<u32> {
    let n = i64::from(n);
    let v = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            // mirror(i mod 2n): 0..n-1 as is, n..2n-1 counted back.
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
        Wrap::Border(_) => {
            if (0..n).contains(&i) {
                i
            } else {
                return None;
            }
        }
    };
    Some(v as u32)
}

/// The exact texel (i, j) under `wrap`: the stored one, or the border colour.
fn texel_at(tex: &Texture2d, wrap: Wrap, i: i64, j: i64) -> [f64; 4] {
    match (
        wrap_index(wrap, i, tex.width),
        wrap_index(wrap, j, tex.height),
    ) {
        (Some(x), Some(y)) => exact_2d(tex, x, y),
        _ => match wrap {
            Wrap::Border(c) => c,
            _ => unreachable!("only the border leaves the texture"),
        },
    }
}

/// One axis of a LINEAR footprint: u = coord * size - 0.5 in fp32, i0 = floor(u), and the
/// weight of i0 + 1 snapped to `bits` fractional bits, down or up.
pub fn linear_axis(a: &mut Arith, coord: f32, size: u32, bits: u32) -> (i64, f64) {
    let u = a.mul_sub(coord, size as f32, 0.5);
    let i0 = u.floor();
    let frac = f64::from(u - i0);
    let scale = f64::from(1u32 << bits);
    let snapped = if a.ch.pick(Row::FilterWeights, 2) == 1 {
        (frac * scale).ceil()
    } else {
        (frac * scale).floor()
    } / scale;
    (i0 as i64, snapped)
}

/// The sub-texel bits this stream snaps at: the device's, or the CTS retry's 4.
pub fn weight_bits(a: &mut Arith, device: u32) -> u32 {
    if a.ch.relaxed(Row::FilterWeights) && a.ch.pick(Row::FilterWeights, 2) == 1 {
        device.min(MINIMUM_PRECISION_BITS)
    } else {
        device
    }
}

/// A filtered value as the blend's arithmetic may return it: within one step of the format
/// of the exact blend (the CTS's per-value budget, the Pass bound), or the CTS's retry's
/// (`freedoms::relaxed_filter`).
pub fn blended(a: &mut Arith, exact: [f64; 4], format: TexelFormat) -> [f32; 4] {
    let (relative, absolute) = if a.ch.relaxed(Row::FilterArithmetic) {
        relaxed_filter(format)
    } else {
        (0.0, FILTER_STEPS * step(format))
    };
    let stored = channels(format);
    let mut c = 0;
    exact.map(|v| {
        c += 1;
        // The unused channels are the constants of "Conversion to RGBA", not filtered.
        if c > stored {
            return v as f32;
        }
        let lean = a.ch.lean(Row::FilterArithmetic);
        let reach = relative * v.abs() + absolute;
        // Just inside the reach, so the fp32 rounding back towards v keeps it there.
        directed(v + 0.999 * lean * reach, -lean)
    })
}

/// A fetch of one level: NEAREST's texel, or LINEAR's blend of four (exact, before the
/// filter arithmetic).
fn level_exact(
    a: &mut Arith,
    tex: &Texture2d,
    wrap: Wrap,
    filter: Filter,
    st: [f32; 2],
    bits: u32,
) -> [f64; 4] {
    match filter {
        Filter::Nearest => {
            let i = a.mul(st[0], tex.width as f32).floor() as i64;
            let j = a.mul(st[1], tex.height as f32).floor() as i64;
            texel_at(tex, wrap, i, j)
        }
        Filter::Linear => {
            let bits = weight_bits(a, bits);
            let (i0, alpha) = linear_axis(a, st[0], tex.width, bits);
            let (j0, beta) = linear_axis(a, st[1], tex.height, bits);
            let t = |di: i64, dj: i64| texel_at(tex, wrap, i0 + di, j0 + dj);
            let (t00, t10, t01, t11) = (t(0, 0), t(1, 0), t(0, 1), t(1, 1));
            std::array::from_fn(|c| {
                (1.0 - alpha) * (1.0 - beta) * t00[c]
                    + alpha * (1.0 - beta) * t10[c]
                    + (1.0 - alpha) * beta * t01[c]
                    + alpha * beta * t11[c]
            })
        }
    }
}

/// The levels a lookup reads at image level d' and their weights ("Image Level(s)
/// Selection"): NEAREST one level (either rounding), LINEAR floor(d') and the next, with δ
/// quantised to mipmapPrecisionBits either way.
pub fn level_weights(
    a: &mut Arith,
    mode: MipMode,
    d: f64,
    levels: usize,
    mipmap_bits: u32,
) -> [(usize, f64); 2] {
    let q = (levels - 1) as f64;
    let d = d.clamp(0.0, q);
    match mode {
        MipMode::Nearest => {
            let level = if a.ch.pick(Row::MipRounding, 2) == 1 {
                (d + 0.5).floor()
            } else {
                (d + 0.5).ceil() - 1.0
            };
            [(level.clamp(0.0, q) as usize, 1.0), (0, 0.0)]
        }
        MipMode::Linear => {
            let hi = d.floor();
            let scale = f64::from(1u32 << mipmap_bits);
            let delta = if a.ch.pick(Row::Lod, 2) == 1 {
                ((d - hi) * scale).ceil()
            } else {
                ((d - hi) * scale).floor()
            } / scale;
            let next = (hi as usize + 1).min(levels - 1);
            [(hi as usize, 1.0 - delta), (next, delta)]
        }
    }
}

/// A 2D lookup of `chain` at (s, t) and image level d': the filtered value in fp32.
#[allow(clippy::too_many_arguments)]
pub fn fetch_2d(
    a: &mut Arith,
    chain: &[Texture2d],
    wrap: Wrap,
    filter: Filter,
    mode: MipMode,
    st: [f32; 2],
    d: f64,
    (sub_texel_bits, mipmap_bits): (u32, u32),
) -> [f32; 4] {
    let format = chain[0].format;
    let weights = level_weights(a, mode, d, chain.len(), mipmap_bits);
    let mut exact = [0.0; 4];
    for (level, w) in weights {
        if w == 0.0 {
            continue;
        }
        let v = level_exact(a, &chain[level], wrap, filter, st, sub_texel_bits);
        for c in 0..4 {
            exact[c] += w * v[c];
        }
    }
    // NEAREST with one level read is a conversion alone; anything blended (LINEAR, or a
    // LINEAR mipmap, whose weighted sum the spec writes even where δ = 0) is a filtered value.
    let blends = filter == Filter::Linear || mode == MipMode::Linear;
    if blends {
        blended(a, exact, format)
    } else {
        converted(a.ch, format, exact)
    }
}
