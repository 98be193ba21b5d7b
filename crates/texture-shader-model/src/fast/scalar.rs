//! The general fast path: any technique, a block of fragments a stage at a time, in f32 from
//! end to end as the GLSL runs it. `shade::<f32>` is the same program with every intermediate
//! kept for the probes and with f64 sampling; this keeps only the colour and samples in f32.
//!
//! Where a footprint needs what this path does not model (a seamless cube edge, mirrored or
//! border addressing), that one fetch goes through `sample`'s f64 code: the same filter, only
//! slower.

use super::super::sample::{self, Axis, Wrap};
use super::super::stages;
use super::super::Filter;
use crate::program::{ReflectForm, Technique};
use crate::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};

/// One texel of `tex` in f32, by Vulkan's "Conversion from Normalized Fixed-Point to
/// Floating-Point" (as `TexelFormat::decode`, one rounding to f32 instead of f64).
#[inline(always)]
fn texel(tex: &Texture2d, x: u32, y: u32) -> [f32; 4] {
    let b = &tex.bytes;
    let at = (y as usize * tex.width as usize + x as usize) * tex.format.bytes_per_texel();
    let snorm8 = |c: u8| (f32::from(c as i8) / 127.0).max(-1.0);
    match tex.format {
        TexelFormat::Rgba8Unorm => unorm8_texel(&b[at..at + 4]),
        TexelFormat::Rg16Snorm => {
            let c = |i: usize| i16::from_le_bytes([b[at + i], b[at + i + 1]]);
            let snorm = |v: i16| (f32::from(v) / 32767.0).max(-1.0);
            [snorm(c(0)), snorm(c(2)), 0.0, 1.0]
        }
        TexelFormat::Rg8Snorm => [snorm8(b[at]), snorm8(b[at + 1]), 0.0, 1.0],
        TexelFormat::R8Unorm => [f32::from(b[at]) / 255.0, 0.0, 0.0, 1.0],
        TexelFormat::Rgba8Snorm => [
            snorm8(b[at]),
            snorm8(b[at + 1]),
            snorm8(b[at + 2]),
            snorm8(b[at + 3]),
        ],
        TexelFormat::Rgba16Sfloat => [0, 1, 2, 3]
            .map(|i| half::f16::from_le_bytes([b[at + 2 * i], b[at + 2 * i + 1]]).to_f32()),
    }
}

#[inline(always)]
pub(super) fn unorm8_texel(b: &[u8]) -> [f32; 4] {
    [
        f32::from(b[0]) / 255.0,
        f32::from(b[1]) / 255.0,
        f32::from(b[2]) / 255.0,
        f32::from(b[3]) / 255.0,
    ]
}

#[inline(always)]
pub(super) fn lerp(a: [f32; 4], b: [f32; 4], t: f32) -> [f32; 4] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
        a[3] + (b[3] - a[3]) * t,
    ]
}

/// The two texels of a linear footprint's axis under REPEAT or CLAMP_TO_EDGE ("Wrapping
/// Operation"); `None` for the modes the fast path leaves to `sample`.
#[inline(always)]
fn wrap_pair(wrap: Wrap, i0: i32, n: u32) -> Option<(u32, u32)> {
    let n = n as i32;
    match wrap {
        Wrap::Repeat => {
            let a = i0.rem_euclid(n);
            Some((a as u32, if a + 1 == n { 0 } else { a as u32 + 1 }))
        }
        Wrap::ClampToEdge => Some((i0.clamp(0, n - 1) as u32, (i0 + 1).clamp(0, n - 1) as u32)),
        Wrap::MirroredRepeat | Wrap::Border(_) => None,
    }
}

/// u = coord * size - 0.5, split into the first texel and the weight of the second (Vulkan
/// "Texel Filtering").
#[inline(always)]
pub(super) fn axis(coord: f32, size: u32) -> (i32, f32) {
    let u = coord * size as f32 - 0.5;
    let i0 = u.floor();
    (i0 as i32, u - i0)
}

/// A 2D fetch with its addressing and filter.
#[derive(Clone, Copy)]
pub(super) struct Map<'a> {
    pub tex: &'a Texture2d,
    pub wrap: Wrap,
    pub filter: Filter,
}

impl Map<'_> {
    #[inline(always)]
    fn fetch(&self, s: f32, t: f32) -> [f32; 4] {
        let tex = self.tex;
        match self.filter {
            Filter::Linear => {
                let ((i, a), (j, b)) = (axis(s, tex.width), axis(t, tex.height));
                match (
                    wrap_pair(self.wrap, i, tex.width),
                    wrap_pair(self.wrap, j, tex.height),
                ) {
                    (Some((x0, x1)), Some((y0, y1))) => {
                        let top = lerp(texel(tex, x0, y0), texel(tex, x1, y0), a);
                        let bottom = lerp(texel(tex, x0, y1), texel(tex, x1, y1), a);
                        lerp(top, bottom, b)
                    }
                    _ => self.slow(s, t),
                }
            }
            Filter::Nearest => match self.wrap {
                Wrap::Repeat | Wrap::ClampToEdge => {
                    let pick = |c: f32, n: u32| {
                        let i = (c * n as f32).floor() as i32;
                        match self.wrap {
                            Wrap::Repeat => i.rem_euclid(n as i32) as u32,
                            _ => i.clamp(0, n as i32 - 1) as u32,
                        }
                    };
                    texel(tex, pick(s, tex.width), pick(t, tex.height))
                }
                _ => self.slow(s, t),
            },
        }
    }

    #[cold]
    fn slow(&self, s: f32, t: f32) -> [f32; 4] {
        let (s, t) = (f64::from(s), f64::from(t));
        let c = match self.filter {
            Filter::Linear => sample::texture2d_linear(
                self.tex,
                self.wrap,
                Axis::linear(s, self.tex.width),
                Axis::linear(t, self.tex.height),
            ),
            Filter::Nearest => sample::texture2d_nearest(self.tex, self.wrap, s, t),
        };
        c.map(|v| v as f32)
    }
}

/// The face of direction r and its (sc, tc, |ma|) in f32: `texture::select_face`'s rule (ties
/// z > y > x, the sign bit picking the face) and the table in "Cube Map Face Selection", written
/// as selects so a loop over lanes vectorises.
#[inline(always)]
pub(super) fn face_of(r: [f32; 3]) -> (usize, f32, f32, f32) {
    let [x, y, z] = r;
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    if az >= ax && az >= ay {
        let neg = z.is_sign_negative();
        (4 + usize::from(neg), if neg { -x } else { x }, -y, az)
    } else if ay >= ax {
        let neg = y.is_sign_negative();
        (2 + usize::from(neg), x, if neg { -z } else { z }, ay)
    } else {
        let neg = x.is_sign_negative();
        (usize::from(neg), if neg { z } else { -z }, -y, ax)
    }
}

/// A cube fetch at direction r: the face by `face_of`, then the face coordinates.
#[inline(always)]
fn cube_fetch(cube: &CubeMap, filter: Filter, r: [f32; 3]) -> [f32; 4] {
    let (face, sc, tc, ma) = face_of(r);
    let (s, t) = (0.5 * sc / ma + 0.5, 0.5 * tc / ma + 0.5);
    let n = cube.size;
    let texels = &cube.faces[face];
    let face_texel = |x: u32, y: u32| {
        let at = ((y * n + x) * 4) as usize;
        unorm8_texel(&texels[at..at + 4])
    };
    match filter {
        Filter::Linear => {
            let ((i, a), (j, b)) = (axis(s, n), axis(t, n));
            let inside = |k: i32| k >= 0 && k + 1 < n as i32;
            if !(inside(i) && inside(j)) {
                return cube_edge(cube, face, (i, a), (j, b));
            }
            let (x, y) = (i as u32, j as u32);
            let top = lerp(face_texel(x, y), face_texel(x + 1, y), a);
            let bottom = lerp(face_texel(x, y + 1), face_texel(x + 1, y + 1), a);
            lerp(top, bottom, b)
        }
        Filter::Nearest => {
            let pick = |c: f32| ((c * n as f32).floor() as i32).clamp(0, n as i32 - 1) as u32;
            face_texel(pick(s), pick(t))
        }
    }
}

/// A footprint that reaches past the face: the seamless filter of "Cube Map Edge Handling".
#[cold]
pub(super) fn cube_edge(cube: &CubeMap, face: usize, s: (i32, f32), t: (i32, f32)) -> [f32; 4] {
    let axis = |(i0, frac): (i32, f32)| Axis {
        i0: i64::from(i0),
        frac: f64::from(frac),
    };
    sample::cube_linear(cube, face, axis(s), axis(t))
        .0
        .map(|v| v as f32)
}

/// The program of one technique, its textures resolved.
pub(super) struct Program<'a> {
    pub technique: Technique,
    pub format: NormalFormat,
    pub form: ReflectForm,
    pub projective: crate::program::Projective,
    pub offset_matrix: [f32; 4],
    pub mag_scale: f32,
    pub mag_bias: f32,
    pub stage0: Option<Map<'a>>,
    pub mag: Option<Map<'a>>,
    pub env: Option<Map<'a>>,
    pub cube: Option<(&'a CubeMap, Filter)>,
}

/// One block of fragments' coordinates, in f32 as the GLSL receives them.
pub(super) type Coords = [[f32; 4]; 4];

impl Program<'_> {
    /// Stage 0's (s, t): (s/q, t/q) in a projective program.
    #[inline(always)]
    fn stage0_st(&self, tc: &Coords) -> (f32, f32) {
        let [s, t, _, q] = tc[0];
        if self.projective.stage0 {
            (s / q, t / q)
        } else {
            (s, t)
        }
    }

    /// Stage 0's fetch for each fragment of the block.
    #[inline(always)]
    fn fetch_stage0(&self, tcs: &[Coords], out: &mut [[f32; 4]]) {
        let Some(map) = self.stage0 else { return };
        for (tc, texel) in tcs.iter().zip(out) {
            let (s, t) = self.stage0_st(tc);
            *texel = map.fetch(s, t);
        }
    }

    #[inline(always)]
    pub(super) fn shade_block(&self, tcs: &[Coords], out: &mut [[f32; 4]]) {
        let mut texels = [[0.0f32; 4]; super::BLOCK];
        let texels = &mut texels[..tcs.len()];
        self.fetch_stage0(tcs, texels);
        match self.technique {
            Technique::Reflect => self.reflect(tcs, texels, out),
            Technique::PerVertex => {
                let (cube, filter) = self.cube.expect("per-vertex reads the cube");
                for (tc, c) in tcs.iter().zip(out) {
                    *c = cube_fetch(cube, filter, [tc[0][0], tc[0][1], tc[0][2]]);
                }
            }
            Technique::Offset | Technique::OffsetScale => self.offset(tcs, texels, out),
            Technique::DotTexture2d => {
                let env = self.env.expect("dot-texture-2d reads the environment map");
                for ((tc, t), c) in tcs.iter().zip(texels.iter()).zip(out) {
                    let op = [t[0], t[1], t[2]];
                    let s = stages::dot([tc[1][0], tc[1][1], tc[1][2]], op);
                    let u = stages::dot([tc[2][0], tc[2][1], tc[2][2]], op);
                    *c = env.fetch(s, u);
                }
            }
        }
    }

    /// The three DOT_PRODUCT rows and DOT_PRODUCT_REFLECT_CUBE_MAP, a stage at a time.
    #[inline(always)]
    fn reflect(&self, tcs: &[Coords], texels: &[[f32; 4]], out: &mut [[f32; 4]]) {
        let (cube, filter) = self.cube.expect("reflect reads the cube");
        let mut dirs = [[0.0f32; 3]; super::BLOCK];
        let dirs = &mut dirs[..tcs.len()];
        for ((tc, t), r) in tcs.iter().zip(texels).zip(dirs.iter_mut()) {
            let n = stages::decode_normal::<f32>(self.format, t.map(f64::from));
            let row = |k: usize| stages::dot([tc[k][0], tc[k][1], tc[k][2]], n);
            let n_prime = [row(1), row(2), row(3)];
            let e = [tc[1][3], tc[2][3], tc[3][3]];
            *r = stages::reflect_by_form(self.form, n_prime, e);
        }
        for (r, c) in dirs.iter().zip(out) {
            *c = cube_fetch(cube, filter, *r);
        }
    }

    /// OFFSET_TEXTURE_2D (and its SCALE): the dependent fetch at (s, t) + A (ds, dt).
    #[inline(always)]
    fn offset(&self, tcs: &[Coords], texels: &[[f32; 4]], out: &mut [[f32; 4]]) {
        let env = self
            .env
            .expect("the offset techniques read the environment map");
        for ((tc, t), c) in tcs.iter().zip(texels).zip(out.iter_mut()) {
            let [s, u, _, q] = tc[1];
            let base = if self.projective.offset {
                [s / q, u / q]
            } else {
                [s, u]
            };
            let base = base.map(f64::from);
            let st = stages::offset_coords(base, self.offset_matrix, [t[0], t[1]]);
            *c = env.fetch(st[0], st[1]);
        }
        if self.technique == Technique::OffsetScale {
            let mag = self.mag.expect("OFFSET_TEXTURE_2D_SCALE reads MAG");
            for (tc, c) in tcs.iter().zip(out) {
                let (s, t) = self.stage0_st(tc);
                let m = mag.fetch(s, t)[0];
                let scale = stages::offset_scale(m, self.mag_scale, self.mag_bias);
                for v in &mut c[..3] {
                    *v *= scale;
                }
            }
        }
    }
}

impl<'a> Program<'a> {
    /// The scene's program with its textures, addressing and filters resolved.
    pub(super) fn of(p: &super::super::Params, t: &super::super::Textures<'a>) -> Self {
        fn map(tex: Option<&Texture2d>, wrap: Wrap, filter: Filter) -> Option<Map<'_>> {
            tex.map(|tex| Map { tex, wrap, filter })
        }
        Program {
            technique: p.technique,
            format: p.normal_format,
            form: p.reflect_form,
            projective: p.projective,
            offset_matrix: p.offset_matrix,
            mag_scale: p.mag_scale,
            mag_bias: p.mag_bias,
            stage0: map(t.stage0, t.stage0_wrap, t.stage0_filter),
            mag: map(t.mag, t.stage0_wrap, t.stage0_filter),
            env: map(t.env, t.env_wrap, t.env_filter),
            cube: t.cube.map(|c| (c, t.cube_filter)),
        }
    }
}
