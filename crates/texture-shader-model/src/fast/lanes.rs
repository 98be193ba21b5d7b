//! The reflect program across a block of lanes (struct of arrays): stage 0's normal-map fetch,
//! the three DOT_PRODUCT rows and DOT_PRODUCT_REFLECT_CUBE_MAP, the cube fetch. Each stage is
//! a short loop of plain arithmetic over all `BLOCK` lanes, which the compiler turns into
//! 8-wide vector instructions in the AVX2 build, and the texel loads between them are gather
//! loops over the lanes in use. The arithmetic is `scalar`'s, operation for operation.
//!
//! Three things are written for the vectoriser. Rust's float-to-int `as` saturates, which LLVM
//! keeps scalar, so an integral float becomes an integer through its bits (`int_of`, and
//! `super::unorm8`), after a clamp to +-2^22 that changes nothing a texture can address. A
//! choice of the program (projective or not, REPEAT or CLAMP_TO_EDGE) is taken outside the
//! loops over lanes, and a lane's own choice (a cube footprint on its face or across an edge)
//! is a select, not a branch: either kept a loop scalar, two lanes to an xmm register and a
//! branch per lane (perf annotate; the two loops were a fifth of the row function). And every
//! loop runs over all lanes, whatever the block holds: lanes past `len` compute on stale inputs
//! and are never loaded from or written out.
//!
//! It covers the reflect programs of the demos and the bench: an RGB8 or HILO16 normal map with
//! LINEAR filtering, REPEAT on power-of-two sizes or CLAMP_TO_EDGE, a LINEAR cube, and the fp32
//! formulations. Anything else runs on `scalar`.

use super::scalar::{self, Program};
use super::{pack, unorm8, Lanes, BLOCK};
use crate::program::{ReflectForm, Technique};
use crate::sample::Wrap;
use crate::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use crate::{stages, Filter};

type Block<T> = [T; BLOCK];

pub(super) struct Reflect<'a> {
    normal: &'a Texture2d,
    /// The normal map's texels as words (4 bytes each, little-endian).
    normal_texels: &'a [u32],
    /// The cube's six faces one after another, as words: texel i of face f is word
    /// f size^2 + i, so a lane's gather is one indexed load whatever its face.
    cube_texels: Vec<u32>,
    hilo: bool,
    repeat: bool,
    cube: &'a CubeMap,
    form: ReflectForm,
    projective: bool,
}

/// A bilinear footprint: each corner's texel index, and the two weights.
struct Footprint {
    at: [Block<u32>; 4],
    a: Block<f32>,
    b: Block<f32>,
}

/// The integer value of an integral float in [-2^22, 2^22]: 1.5 * 2^23 added puts it in the
/// low mantissa bits.
#[inline(always)]
fn int_of(f: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0;
    (f.clamp(-4_194_304.0, 4_194_304.0) + MAGIC).to_bits() as i32 - MAGIC.to_bits() as i32
}

/// u = coord * size - 0.5, split into the first texel and the second's weight (`scalar::axis`).
#[inline(always)]
fn axis(coord: f32, size: u32) -> (i32, f32) {
    let u = coord * size as f32 - 0.5;
    let i0 = u.floor();
    (int_of(i0), u - i0)
}

/// The two texels of an axis under REPEAT, by mask (power-of-two sizes).
#[inline(always)]
fn repeat(i: i32, n: u32) -> (u32, u32) {
    let mask = n as i32 - 1;
    ((i & mask) as u32, ((i + 1) & mask) as u32)
}

/// The two texels of an axis under CLAMP_TO_EDGE.
#[inline(always)]
fn clamp_to_edge(i: i32, n: u32) -> (u32, u32) {
    let last = n as i32 - 1;
    (i.clamp(0, last) as u32, (i + 1).clamp(0, last) as u32)
}

impl Footprint {
    /// Each corner's texel index in a w x h map from the lanes' first texels (xi, yi).
    #[inline(always)]
    fn corners(
        &mut self,
        xi: &Block<i32>,
        yi: &Block<i32>,
        (w, h): (u32, u32),
        wrap: impl Fn(i32, u32) -> (u32, u32),
    ) {
        for i in 0..BLOCK {
            let ((x0, x1), (y0, y1)) = (wrap(xi[i], w), wrap(yi[i], h));
            self.at[0][i] = y0 * w + x0;
            self.at[1][i] = y0 * w + x1;
            self.at[2][i] = y1 * w + x0;
            self.at[3][i] = y1 * w + x1;
        }
    }
}

/// Loads each corner's texel for the lanes in use.
#[inline(always)]
fn gather(words: &[u32], foot: &Footprint, n: usize) -> [Block<u32>; 4] {
    let mut texels = [[0u32; BLOCK]; 4];
    for (corner, at) in texels.iter_mut().zip(&foot.at) {
        for (t, &at) in corner[..n].iter_mut().zip(&at[..n]) {
            *t = u32::from_le(words[at as usize]);
        }
    }
    texels
}

/// 4-byte texels as words, where the allocation is aligned for them (it is, from the system
/// allocator); `None` sends the program to `scalar`.
fn words(bytes: &[u8]) -> Option<&[u32]> {
    bytemuck::try_cast_slice(bytes).ok()
}

#[inline(always)]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// Channel `c` of a packed RGBA8 texel, by `scalar::unorm8_texel`'s quotient.
#[inline(always)]
fn unorm_channel(t: u32, c: u32) -> f32 {
    ((t >> (8 * c)) & 0xff) as f32 / 255.0
}

/// Channel `c` of the four corners filtered: `scalar::lerp`'s order.
#[inline(always)]
fn filter(t: [f32; 4], a: f32, b: f32) -> f32 {
    lerp(lerp(t[0], t[1], a), lerp(t[2], t[3], a), b)
}

impl<'a> Reflect<'a> {
    /// The lane kernel for `p`, if `p` is a reflect program it covers.
    pub(super) fn of(p: &Program<'a>) -> Option<Self> {
        let map = p.stage0?;
        let (cube, cube_filter) = p.cube?;
        let hilo = match (p.format, map.tex.format) {
            (NormalFormat::Rgb8, TexelFormat::Rgba8Unorm) => false,
            (NormalFormat::Hilo16, TexelFormat::Rg16Snorm) => true,
            _ => return None,
        };
        let pow2 = map.tex.width.is_power_of_two() && map.tex.height.is_power_of_two();
        let repeat = match map.wrap {
            Wrap::Repeat if pow2 => true,
            Wrap::ClampToEdge => false,
            _ => return None,
        };
        let covered = p.technique == Technique::Reflect
            && map.filter == Filter::Linear
            && cube_filter == Filter::Linear
            && p.form != ReflectForm::Fp16;
        let mut cube_texels = Vec::with_capacity(6 * cube.size as usize * cube.size as usize);
        for face in &cube.faces {
            cube_texels.extend_from_slice(words(face)?);
        }
        covered.then_some(Self {
            normal: map.tex,
            normal_texels: words(&map.tex.bytes)?,
            cube_texels,
            hilo,
            repeat,
            cube,
            form: p.form,
            projective: p.projective.stage0,
        })
    }

    /// Stage 0's (s, t) and q if projective; the three rows' (s, t, r, q).
    pub(super) fn reads(&self) -> u16 {
        0xfff0 | 0b11 | if self.projective { 1 << 3 } else { 0 }
    }

    /// The block's colours, RGBA8 packed little-endian.
    #[inline(always)]
    pub(super) fn shade(&self, l: &Lanes, out: &mut Block<u32>) {
        let foot = self.normal_footprint(l);
        let texels = gather(self.normal_texels, &foot, l.len);
        let n = if self.hilo {
            decode_hilo16(&texels, &foot)
        } else {
            decode_rgb8(&texels, &foot)
        };
        // A loop per formulation, so no branch on it is left inside one.
        let r = match self.form {
            ReflectForm::Division => directions(l, &n, ReflectForm::Division),
            ReflectForm::Normalize => directions(l, &n, ReflectForm::Normalize),
            _ => directions(l, &n, ReflectForm::DivisionFree),
        };
        self.cube_fetch(&r, l.len, out);
    }

    /// Stage 0's footprint in the normal map: (s, t), or (s/q, t/q) in a projective program.
    /// The two program choices are taken outside the loops over lanes: inside one they kept
    /// the loop scalar (perf annotate: two lanes to an xmm register, a branch per lane).
    #[inline(always)]
    fn normal_footprint(&self, l: &Lanes) -> Footprint {
        let (w, h) = (self.normal.width, self.normal.height);
        let (mut s, mut t) = (l.tc[0], l.tc[1]);
        if self.projective {
            for ((s, t), q) in s.iter_mut().zip(&mut t).zip(&l.tc[3]) {
                (*s, *t) = (*s / q, *t / q);
            }
        }
        let mut f = Footprint {
            at: [[0; BLOCK]; 4],
            a: [0.0; BLOCK],
            b: [0.0; BLOCK],
        };
        let (mut xi, mut yi) = ([0i32; BLOCK], [0i32; BLOCK]);
        for i in 0..BLOCK {
            (xi[i], f.a[i]) = axis(s[i], w);
            (yi[i], f.b[i]) = axis(t[i], h);
        }
        if self.repeat {
            f.corners(&xi, &yi, (w, h), repeat);
        } else {
            f.corners(&xi, &yi, (w, h), clamp_to_edge);
        }
        f
    }

    /// TEXTURE_CUBE_MAP at each lane's R: the face and footprint across the lanes, the texel
    /// loads, the filter; a footprint that reaches past its face is filtered seamlessly by
    /// `scalar::cube_edge`.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // a lane reads three arrays and writes four
    fn cube_fetch(&self, r: &[Block<f32>; 3], n: usize, out: &mut Block<u32>) {
        let faces = cube_faces(r);
        let size = self.cube.size;
        let mut foot = Footprint {
            at: [[0; BLOCK]; 4],
            a: [0.0; BLOCK],
            b: [0.0; BLOCK],
        };
        let mut axes = [[0i32; BLOCK]; 2];
        for i in 0..BLOCK {
            (axes[0][i], foot.a[i]) = axis(0.5 * faces.sc[i] / faces.ma[i] + 0.5, size);
            (axes[1][i], foot.b[i]) = axis(0.5 * faces.tc[i] / faces.ma[i] + 0.5, size);
        }
        // Selects, not branches, so the loop stays a vector loop; `as u32` sends a negative
        // first texel past size - 1, so one compare tests both ends. An edge lane loads its
        // face's texel 0 four times and is filtered below.
        let mut edge = [false; BLOCK];
        for i in 0..BLOCK {
            let (si, ti) = (axes[0][i] as u32, axes[1][i] as u32);
            edge[i] = (si >= size.wrapping_sub(1)) | (ti >= size.wrapping_sub(1));
            let face = faces.face[i] * size * size;
            let (at, dx, dy) = if edge[i] {
                (face, 0, 0)
            } else {
                (face + ti * size + si, 1, size)
            };
            foot.at[0][i] = at;
            foot.at[1][i] = at + dx;
            foot.at[2][i] = at + dy;
            foot.at[3][i] = at + dx + dy;
        }
        let mut texels = [[0u32; BLOCK]; 4];
        for (corner, at) in texels.iter_mut().zip(&foot.at) {
            for (t, &at) in corner[..n].iter_mut().zip(&at[..n]) {
                *t = u32::from_le(self.cube_texels[at as usize]);
            }
        }
        for i in 0..BLOCK {
            let channel = |c: u32| {
                let t = [0, 1, 2, 3].map(|k| unorm_channel(texels[k][i], c));
                unorm8(filter(t, foot.a[i], foot.b[i]))
            };
            out[i] = channel(0) | channel(1) << 8 | channel(2) << 16 | channel(3) << 24;
        }
        for i in (0..n).filter(|&i| edge[i]) {
            let s = (axes[0][i], foot.a[i]);
            let t = (axes[1][i], foot.b[i]);
            let c = scalar::cube_edge(self.cube, faces.face[i] as usize, s, t);
            out[i] = pack(c);
        }
    }
}

/// The decoded HILO16 normal: (hi, lo) filtered, z = sqrt(max(0, 1 - hi^2 - lo^2)).
#[inline(always)]
fn decode_hilo16(texels: &[Block<u32>; 4], f: &Footprint) -> [Block<f32>; 3] {
    let mut n = [[0.0f32; BLOCK]; 3];
    for i in 0..BLOCK {
        let snorm = |c: u32| (f32::from(c as u16 as i16) / 32767.0).max(-1.0);
        let hi = filter([0, 1, 2, 3].map(|k| snorm(texels[k][i])), f.a[i], f.b[i]);
        let lo = filter(
            [0, 1, 2, 3].map(|k| snorm(texels[k][i] >> 16)),
            f.a[i],
            f.b[i],
        );
        let d = stages::decode_normal::<f32>(
            NormalFormat::Hilo16,
            [f64::from(hi), f64::from(lo), 0.0, 1.0],
        );
        (n[0][i], n[1][i], n[2][i]) = (d[0], d[1], d[2]);
    }
    n
}

/// The decoded RGB8 normal: EXPAND_NORMAL 2c - 1 of each filtered channel.
#[inline(always)]
fn decode_rgb8(texels: &[Block<u32>; 4], f: &Footprint) -> [Block<f32>; 3] {
    let mut n = [[0.0f32; BLOCK]; 3];
    for i in 0..BLOCK {
        let channel = |c: u32| {
            let t = [0, 1, 2, 3].map(|k| unorm_channel(texels[k][i], c));
            f64::from(filter(t, f.a[i], f.b[i]))
        };
        let texel = [channel(0), channel(1), channel(2), 1.0];
        let d = stages::decode_normal::<f32>(NormalFormat::Rgb8, texel);
        (n[0][i], n[1][i], n[2][i]) = (d[0], d[1], d[2]);
    }
    n
}

/// The three texel-matrix rows and R in formulation `form` with its defined behaviour;
/// inlined with a constant `form`.
#[inline(always)]
fn directions(l: &Lanes, n: &[Block<f32>; 3], form: ReflectForm) -> [Block<f32>; 3] {
    let mut r = [[0.0f32; BLOCK]; 3];
    for i in 0..BLOCK {
        let nn = [n[0][i], n[1][i], n[2][i]];
        let row =
            |k: usize| stages::dot([l.tc[4 * k][i], l.tc[4 * k + 1][i], l.tc[4 * k + 2][i]], nn);
        let e = [l.tc[7][i], l.tc[11][i], l.tc[15][i]];
        let d = stages::reflect_by_form(form, [row(1), row(2), row(3)], e);
        (r[0][i], r[1][i], r[2][i]) = (d[0], d[1], d[2]);
    }
    r
}

/// Each lane's face and (sc, tc, |ma|), by `scalar::face_of`.
struct Faces {
    face: Block<u32>,
    sc: Block<f32>,
    tc: Block<f32>,
    ma: Block<f32>,
}

#[inline(always)]
#[allow(clippy::needless_range_loop)] // a lane reads three arrays and writes four
fn cube_faces(r: &[Block<f32>; 3]) -> Faces {
    let mut f = Faces {
        face: [0; BLOCK],
        sc: [0.0; BLOCK],
        tc: [0.0; BLOCK],
        ma: [0.0; BLOCK],
    };
    for i in 0..BLOCK {
        let (face, sc, tc, ma) = scalar::face_of([r[0][i], r[1][i], r[2][i]]);
        (f.face[i], f.sc[i], f.tc[i], f.ma[i]) = (face as u32, sc, tc, ma);
    }
    f
}
