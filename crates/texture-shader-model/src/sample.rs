//! Texel sampling by the Vulkan rules ("Texel Filtering", "Wrapping Operation", "Cube Map Face
//! Selection", "Cube Map Edge Handling"). Filter weights are explicit inputs, so the verifier
//! can evaluate the extremes that subTexelPrecisionBits allows. This file holds the axes, the
//! wrap modes and 2D fetches; the cube's are in `cube`.

use crate::texture::Texture2d;

mod cube;
pub use cube::*;

/// One axis of a linear footprint: texel i0 and i0 + 1 with weight `frac` on i0 + 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// The lower texel index.
    pub i0: i64,
    /// The weight of texel i0 + 1.
    pub frac: f64,
}

impl Axis {
    /// u = coord * size - 0.5; i0 = floor(u); frac = u - i0 (Vulkan "Texel Filtering").
    pub fn linear(coord: f64, size: u32) -> Self {
        let u = coord * f64::from(size) - 0.5;
        let i0 = u.floor();
        Self {
            i0: i0 as i64,
            frac: u - i0,
        }
    }

    /// The weight snapped down and up to `bits` fractional bits: an implementation may snap
    /// either way (subTexelPrecisionBits).
    pub fn snapped(self, bits: u32, up: bool) -> Self {
        let scale = f64::from(1u32 << bits);
        let f = self.frac * scale;
        let frac = if up { f.ceil() } else { f.floor() } / scale;
        Self { i0: self.i0, frac }
    }
}

/// Sampler address modes of the 2D maps ("Wrapping Operation"), with the border colour the
/// border mode reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wrap {
    /// The normal, DSDT and MAG maps tile over the surface (the demos' choice).
    Repeat,
    /// The 2D environment map, as in the offset_bump_mapping demo.
    ClampToEdge,
    /// Mirrored repeat.
    MirroredRepeat,
    /// Outside the texture the border colour (RGBA).
    Border([f64; 4]),
}

impl Wrap {
    /// The wrap of a sampler address mode, with its border colour.
    pub fn of(address: crate::texture::Address, border: crate::texture::Border) -> Self {
        use crate::texture::Address;
        match address {
            Address::Repeat => Wrap::Repeat,
            Address::ClampToEdge => Wrap::ClampToEdge,
            Address::MirroredRepeat => Wrap::MirroredRepeat,
            Address::ClampToBorder => Wrap::Border(border.rgba()),
        }
    }

    /// The texel index i addresses, or `None` for the border.
    fn texel(self, i: i64, size: u32) -> Option<u32> {
        let n = i64::from(size);
        if (0..n).contains(&i) {
            // Inside the texture every mode is the identity; the remainder is slow.
            return Some(i as u32);
        }
        match self {
            Wrap::Repeat => Some(i.rem_euclid(n) as u32),
            Wrap::ClampToEdge => Some(clamp_to_edge(i, size)),
            Wrap::MirroredRepeat => {
                // mirror((i mod 2n) - n) counted back from n - 1: the texture, then its mirror.
                let t = i.rem_euclid(2 * n);
                Some(if t < n { t } else { 2 * n - 1 - t } as u32)
            }
            Wrap::Border(_) => None,
        }
    }

    /// Texel (i, j) of `tex` under this addressing: the stored texel, or the border colour.
    fn fetch(self, tex: &Texture2d, i: i64, j: i64) -> [f64; 4] {
        match (self.texel(i, tex.width), self.texel(j, tex.height), self) {
            (Some(x), Some(y), _) => tex.texel(x, y),
            (_, _, Wrap::Border(c)) => c,
            _ => unreachable!("only the border mode leaves the texture"),
        }
    }
}

fn clamp_to_edge(i: i64, size: u32) -> u32 {
    i.clamp(0, i64::from(size) - 1) as u32
}

fn lerp4(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
        a[3] + (b[3] - a[3]) * t,
    ]
}

/// A bilinear cell's four texels: (i0, j0), (i0 + 1, j0), (i0, j0 + 1), (i0 + 1, j0 + 1).
type Cell = [[f64; 4]; 4];

fn texture2d_cell(tex: &Texture2d, wrap: Wrap, i0: i64, j0: i64) -> Cell {
    [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(di, dj)| wrap.fetch(tex, i0 + di, j0 + dj))
}

/// The bilinear blend of a cell at weights (a, b): along s, then t.
fn blend(c: &Cell, a: f64, b: f64) -> [f64; 4] {
    let top = lerp4(c[0], c[1], a);
    let bottom = lerp4(c[2], c[3], a);
    lerp4(top, bottom, b)
}

/// Bilinear fetch of a 2D texture.
pub fn texture2d_linear(tex: &Texture2d, wrap: Wrap, s: Axis, t: Axis) -> [f64; 4] {
    blend(&texture2d_cell(tex, wrap, s.i0, t.i0), s.frac, t.frac)
}

/// `corner_range` of `texture2d_linear` over axes of one cell (`cell_axes`): the cell's four
/// texels are read once, not at each corner (a failing frame's verifier spent 7 % of its time
/// decoding them again, perf).
pub fn texture2d_cell_range(
    tex: &Texture2d,
    wrap: Wrap,
    s: [Axis; 2],
    t: [Axis; 2],
) -> ([f64; 4], [f64; 4]) {
    debug_assert!(s[0].i0 == s[1].i0 && t[0].i0 == t[1].i0, "axes of one cell");
    let cell = texture2d_cell(tex, wrap, s[0].i0, t[0].i0);
    corner_range(s, t, |a, b| blend(&cell, a.frac, b.frac))
}

/// A coordinate range's two ends as filter axes, the weights snapped outwards (down at the
/// low end, up at the high one: subTexelPrecisionBits); `Some` when both ends lie in one
/// bilinear cell.
pub fn cell_axes(r: [f64; 2], size: u32, bits: u32) -> Option<[Axis; 2]> {
    let a = [
        Axis::linear(r[0], size).snapped(bits, false),
        Axis::linear(r[1], size).snapped(bits, true),
    ];
    (a[0].i0 == a[1].i0).then_some(a)
}

/// The per-channel extremes of a bilinear fetch over one cell's box of weights: the filter is
/// linear in each weight, so they lie at the box's corners.
pub fn corner_range(
    s: [Axis; 2],
    t: [Axis; 2],
    fetch: impl Fn(Axis, Axis) -> [f64; 4],
) -> ([f64; 4], [f64; 4]) {
    let mut lo = [f64::INFINITY; 4];
    let mut hi = [f64::NEG_INFINITY; 4];
    for a in s {
        for b in t {
            include(&mut lo, &mut hi, fetch(a, b), None);
        }
    }
    (lo, hi)
}

/// The range of a LINEAR 2D fetch whose coordinates lie in `s_range` x `t_range`, when they
/// stay inside one bilinear cell (`corner_range`); `None` when the box spans cells.
pub fn texture2d_linear_cell_range(
    tex: &Texture2d,
    wrap: Wrap,
    s_range: [f64; 2],
    t_range: [f64; 2],
    bits: u32,
) -> Option<([f64; 4], [f64; 4])> {
    let s = cell_axes(s_range, tex.width, bits)?;
    let t = cell_axes(t_range, tex.height, bits)?;
    Some(texture2d_cell_range(tex, wrap, s, t))
}

/// Nearest fetch of a 2D texture: texel floor(coord * size).
pub fn texture2d_nearest(tex: &Texture2d, wrap: Wrap, s: f64, t: f64) -> [f64; 4] {
    let x = (s * f64::from(tex.width)).floor() as i64;
    let y = (t * f64::from(tex.height)).floor() as i64;
    wrap.fetch(tex, x, y)
}

/// The per-channel range of every texel a 2D fetch may read when its coordinates lie in
/// `s_range` x `t_range` (CTS isLinearRangeValid's fast bound, as for the cube).
pub fn texture2d_range(
    tex: &Texture2d,
    wrap: Wrap,
    filter: crate::Filter,
    s_range: [f64; 2],
    t_range: [f64; 2],
) -> ([f64; 4], [f64; 4]) {
    let (w, h) = (f64::from(tex.width), f64::from(tex.height));
    let span = |r: [f64; 2], n: f64| match filter {
        crate::Filter::Linear => (
            (r[0] * n - 0.5).floor() as i64,
            (r[1] * n - 0.5).floor() as i64 + 1,
        ),
        crate::Filter::Nearest => ((r[0] * n).floor() as i64, (r[1] * n).floor() as i64),
    };
    let (i0, i1) = wrapped_span(wrap, span(s_range, w), tex.width);
    let (j0, j1) = wrapped_span(wrap, span(t_range, h), tex.height);
    let mut lo = [f64::INFINITY; 4];
    let mut hi = [f64::NEG_INFINITY; 4];
    for j in j0..=j1 {
        for i in i0..=i1 {
            include(&mut lo, &mut hi, wrap.fetch(tex, i, j), None);
        }
    }
    (lo, hi)
}

/// An index span cut to the indices that address distinct texels under `wrap`: one period
/// (n for REPEAT, 2n for MIRRORED_REPEAT) from its start, or the texture and the one index
/// past each edge (CLAMP_TO_EDGE's edge texel, CLAMP_TO_BORDER's border).
fn wrapped_span(wrap: Wrap, (i0, i1): (i64, i64), size: u32) -> (i64, i64) {
    let n = i64::from(size);
    match wrap {
        Wrap::Repeat => (i0, i1.min(i0 + n - 1)),
        Wrap::MirroredRepeat => (i0, i1.min(i0 + 2 * n - 1)),
        Wrap::ClampToEdge | Wrap::Border(_) => {
            let (a, b) = (i0.clamp(-1, n), i1.clamp(-1, n));
            (a, b)
        }
    }
}

/// Grows the per-channel range `lo..hi` to hold `low` (and `high`, or `low` again).
pub fn include(lo: &mut [f64; 4], hi: &mut [f64; 4], low: [f64; 4], high: Option<[f64; 4]>) {
    let high = high.unwrap_or(low);
    for k in 0..4 {
        lo[k] = lo[k].min(low[k]);
        hi[k] = hi[k].max(high[k]);
    }
}
