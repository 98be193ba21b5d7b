//! The stage programs as the GLSL writes them (glsl/*.frag, glsl/include/texture_shader.glsl),
//! each operation through this implementation's arithmetic (`arith`, `half16`) and sampling
//! (`sample`, `cube`): what one invocation computes, given its interpolated coordinates and
//! the image level of each lookup.

use half::f16;
use model::program::{ReflectForm, Technique};
use model::texture::NormalFormat;
use model::{levels_of, Params, Textures};

use crate::arith::Arith;
use crate::cube::{fetch_cube, TieRule};
use crate::half16::Half;
use crate::lod::LodRule;
use crate::sample::fetch_2d;

/// The device limits this implementation advertises (VkPhysicalDeviceLimits).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// subPixelPrecisionBits.
    pub sub_pixel_bits: u32,
    /// subTexelPrecisionBits.
    pub sub_texel_bits: u32,
    /// mipmapPrecisionBits.
    pub mipmap_bits: u32,
}

impl Limits {
    /// The limits of the Vulkan 1.4 / Roadmap 2022 profiles (and lavapipe's): 8, 8, 6.
    pub const PROFILE: Limits = Limits {
        sub_pixel_bits: 8,
        sub_texel_bits: 8,
        mipmap_bits: 6,
    };
}

/// What stays the same over a draw: the program, its textures, and the rules this
/// implementation fixed once.
#[derive(Clone, Copy)]
pub struct Draw<'a> {
    /// The program's constant state.
    pub program: Params,
    /// The bound textures and their samplers.
    pub textures: &'a Textures<'a>,
    /// The advertised limits.
    pub limits: Limits,
    /// The cube face tie rule.
    pub tie: TieRule,
    /// Derivatives and the scale factor.
    pub lod: LodRule,
}

/// Everything one invocation computed; a technique's unused values stay zero.
#[derive(Clone, Copy, Debug, Default)]
pub struct Invocation {
    /// The interpolated (s, t, r, q) of units 0 to 3.
    pub tc: [[f32; 4]; 4],
    /// Stage 0's (s/q, t/q).
    pub st0: [f32; 2],
    /// Stage 0's λ (its LOD probe).
    pub lambda0: f32,
    /// Stage 0's filtered texel.
    pub texel: [f32; 4],
    /// The decoded operand.
    pub operand: [f32; 3],
    /// The DOT_PRODUCT results.
    pub dots: [f32; 3],
    /// E = (q1, q2, q3).
    pub eye: [f32; 3],
    /// R, or (s', t', 0).
    pub coords: [f32; 3],
    /// The offset stage's base (s, t) or (s/q, t/q).
    pub base: [f32; 2],
    /// Whether the guard replaced R.
    pub replaced: bool,
    /// The dependent lookup's λ (its LOD probe; 0 with explicit gradients).
    pub lambda_dep: f32,
    /// The colour.
    pub colour: [f32; 4],
}

/// TEXTURE_2D's coordinates: (s/q, t/q), or (s, t) where stage 0 is not projective.
pub fn stage0_coords(a: &mut Arith, tc0: [f32; 4], projective: bool) -> [f32; 2] {
    if projective {
        [a.div(tc0[0], tc0[3]), a.div(tc0[1], tc0[3])]
    } else {
        [tc0[0], tc0[1]]
    }
}

impl Draw<'_> {
    fn bits(&self) -> (u32, u32) {
        (self.limits.sub_texel_bits, self.limits.mipmap_bits)
    }

    /// Stage 0's TEXTURE_2D fetch at image level `d`.
    pub fn stage0_fetch(&self, a: &mut Arith, st: [f32; 2], d: f64) -> [f32; 4] {
        let t = self.textures;
        let chain = levels_of(t.stage0.expect("a stage-0 texture"), t.levels.stage0);
        fetch_2d(
            a,
            chain,
            t.stage0_wrap,
            t.stage0_filter,
            t.levels.stage0_mip,
            st,
            d,
            self.bits(),
        )
    }

    /// DSDT_MAG's mag, at stage 0's coordinates and sampler.
    pub fn mag_fetch(&self, a: &mut Arith, st: [f32; 2], d: f64) -> f32 {
        let t = self.textures;
        let chain = levels_of(t.mag.expect("a mag texture"), t.levels.mag);
        fetch_2d(
            a,
            chain,
            t.stage0_wrap,
            t.stage0_filter,
            t.levels.stage0_mip,
            st,
            d,
            self.bits(),
        )[0]
    }

    /// The dot-product operand of a stage-0 texel (glsl `operand_of`).
    pub fn operand(&self, a: &mut Arith, texel: [f32; 4]) -> [f32; 3] {
        match self.program.technique {
            Technique::Reflect => match self.program.normal_format {
                NormalFormat::Rgb8 => [0, 1, 2].map(|k| a.mul_sub(2.0, texel[k], 1.0)),
                NormalFormat::Hilo8 | NormalFormat::Hilo16 => {
                    let (x, y) = (texel[0], texel[1]);
                    let one_less = a.sub_mul(1.0, x, x);
                    let rest = a.sub_mul(one_less, y, y);
                    let clamped = a.max(0.0, rest);
                    [x, y, a.sqrt(clamped)]
                }
                NormalFormat::Rgba16f => [texel[0], texel[1], texel[2]],
            },
            // glsl/offset.frag reads `.xy`: the probe's z is the constant 0.
            Technique::Offset | Technique::OffsetScale => [texel[0], texel[1], 0.0],
            _ => [texel[0], texel[1], texel[2]],
        }
    }

    /// The stages between the stage-0 fetch and the dependent lookup: the dots, E, R with its
    /// guard, or the offset and dot-texture-2d coordinates.
    pub fn dependent(&self, a: &mut Arith, inv: &mut Invocation) {
        let tc = inv.tc;
        let xyz = |v: [f32; 4]| [v[0], v[1], v[2]];
        match self.program.technique {
            Technique::Reflect => {
                let n = inv.operand;
                inv.dots = [1, 2, 3].map(|i| a.dot3(xyz(tc[i]), n));
                inv.eye = [tc[1][3], tc[2][3], tc[3][3]];
                let r = reflect(a, self.program.reflect_form, inv.dots, inv.eye);
                inv.replaced = !usable(r);
                inv.coords = defined_direction(r, inv.eye);
            }
            Technique::PerVertex => inv.coords = xyz(tc[0]),
            Technique::Offset | Technique::OffsetScale => {
                let d = [inv.texel[0], inv.texel[1]];
                inv.base = stage0_coords(a, tc[1], self.program.projective.offset);
                let m = self.program.offset_matrix;
                // st + mat2(a.xy, a.zw) * dsdt, the matrix product's sums in either order.
                let s = a.dot2([m[0], m[2]], d);
                let t = a.dot2([m[1], m[3]], d);
                inv.coords = [a.add(inv.base[0], s), a.add(inv.base[1], t), 0.0];
            }
            Technique::DotTexture2d => {
                let op = inv.operand;
                let u = a.dot3(xyz(tc[1]), op);
                let v = a.dot3(xyz(tc[2]), op);
                inv.dots = [u, v, 0.0];
                inv.coords = [u, v, 0.0];
            }
        }
    }

    /// The dependent lookup at image level `d`, and the offset-scale variant's MAG factor.
    pub fn lookup(&self, a: &mut Arith, inv: &mut Invocation, d: f64, mag_d: f64) {
        let t = self.textures;
        inv.colour = if self.program.technique.uses_cube() {
            let chain = levels_of(t.cube.expect("a cube"), t.levels.cube);
            fetch_cube(
                a,
                self.tie,
                chain,
                t.cube_filter,
                t.levels.cube_mip,
                inv.coords,
                d,
                self.bits(),
            )
            .colour
        } else {
            let chain = levels_of(t.env.expect("an environment map"), t.levels.env);
            let st = [inv.coords[0], inv.coords[1]];
            fetch_2d(
                a,
                chain,
                t.env_wrap,
                t.env_filter,
                t.levels.env_mip,
                st,
                d,
                self.bits(),
            )
        };
        if self.program.technique == Technique::OffsetScale {
            let mag = self.mag_fetch(a, inv.st0, mag_d);
            let p = self.program;
            let lin = a.mul_add(p.mag_scale, mag, p.mag_bias);
            let factor = lin.clamp(0.0, 1.0);
            for c in 0..3 {
                inv.colour[c] = a.mul(inv.colour[c], factor);
            }
        }
    }
}

/// R in the GLSL's formulation.
pub fn reflect(a: &mut Arith, form: ReflectForm, n: [f32; 3], e: [f32; 3]) -> [f32; 3] {
    match form {
        ReflectForm::Division => {
            let ne = a.dot3(n, e);
            let twice = a.mul(2.0, ne);
            let nn = a.dot_self(n);
            let k = a.div(twice, nn);
            [0, 1, 2].map(|i| a.mul_sub(k, n[i], e[i]))
        }
        ReflectForm::Normalize => {
            let nn = a.dot_self(n);
            let inv = a.inverse_sqrt(nn);
            let nh = n.map(|c| a.mul(c, inv));
            let i = e.map(|c| -c);
            let d = a.dot3(nh, i);
            let twice = a.mul(2.0, d);
            [0, 1, 2].map(|k| a.sub_mul(i[k], twice, nh[k]))
        }
        ReflectForm::DivisionFree => {
            let ne = a.dot3(n, e);
            let nn = a.dot_self(n);
            [0, 1, 2].map(|k| {
                let two_n = a.mul(2.0, n[k]);
                let en = a.mul(e[k], nn);
                a.mul_sub(two_n, ne, en)
            })
        }
        ReflectForm::Fp16 => {
            let mut h = Half { ch: &mut *a.ch };
            let n16 = n.map(|c| h.round(f64::from(c)));
            let e16 = e.map(|c| h.round(f64::from(c)));
            let ne = h.dot3(n16, e16);
            let twice = h.mul(f16::from_f32(2.0), ne);
            let nn = h.dot3(n16, n16);
            let k = h.div(twice, nn);
            [0, 1, 2].map(|i| h.mul_add(k, n16[i], -e16[i]).to_f32())
        }
    }
}

/// glsl `usable_direction`: finite and not zero.
pub fn usable(v: [f32; 3]) -> bool {
    v.iter().all(|c| c.abs() < f32::INFINITY) && v.iter().any(|&c| c != 0.0)
}

/// glsl `defined_direction`: R, else -E, else (0, 0, -1).
pub fn defined_direction(r: [f32; 3], e: [f32; 3]) -> [f32; 3] {
    let minus_e = e.map(|c| -c);
    let fallback = if usable(minus_e) {
        minus_e
    } else {
        [0.0, 0.0, -1.0]
    };
    if usable(r) {
        r
    } else {
        fallback
    }
}
