//! The scene's texture-shader program, interpreted for one fragment: the stage-0 fetch, the
//! dot products, the dependent fetch. Generic over the float type (f32 mirrors the GLSL, f64
//! is the truth); sampling is f64 with explicit filter weights.

use super::sample::{self, Axis, Wrap};
use super::stages::{self, decode_normal, Real};
use super::{Filter, MipMode};
use crate::program::Technique;
use crate::texture::{CubeMap, NormalFormat, Texture2d};

/// The textures the program's stages fetch; which ones are present depends on the technique.
#[derive(Clone, Copy)]
pub struct Textures<'a> {
    /// Stage 0's 2D map (normal map, DSDT, or (ds, dt, 1)); REPEAT.
    pub stage0: Option<&'a Texture2d>,
    /// The MAG channel of DSDT_MAG, sampled with stage 0's coordinates; REPEAT.
    pub mag: Option<&'a Texture2d>,
    /// The environment cube (reflect, per-vertex).
    pub cube: Option<&'a CubeMap>,
    /// The 2D environment map of the offset techniques; CLAMP_TO_EDGE.
    pub env: Option<&'a Texture2d>,
    /// Each texture's filter: the scene-wide `filter` unless `[sampling]` says per stage.
    pub stage0_filter: Filter,
    /// The 2D environment map's filter.
    pub env_filter: Filter,
    /// The cube's filter.
    pub cube_filter: Filter,
    /// Stage 0's addressing (its MAG too): REPEAT unless the scene's `[sampling]` says.
    pub stage0_wrap: Wrap,
    /// The 2D environment map's: CLAMP_TO_EDGE unless the scene says.
    pub env_wrap: Wrap,
    /// The mip chains where the scene has them (`mipmaps = true`).
    pub levels: Levels<'a>,
}

/// Each texture's mip chain, level 0 first (level 0 is the texture above), and how its lookup
/// blends levels. An empty or one-level chain is a texture of one level: its LOD cannot
/// change what a lookup reads.
#[derive(Clone, Copy, Default)]
pub struct Levels<'a> {
    /// Stage 0's chain.
    pub stage0: &'a [Texture2d],
    /// MAG's chain.
    pub mag: &'a [Texture2d],
    /// The 2D environment map's chain.
    pub env: &'a [Texture2d],
    /// The cube's chain.
    pub cube: &'a [CubeMap],
    /// How stage 0's lookup blends levels.
    pub stage0_mip: MipMode,
    /// How the 2D environment lookup blends levels.
    pub env_mip: MipMode,
    /// How the cube lookup blends levels.
    pub cube_mip: MipMode,
}

impl<'a> Textures<'a> {
    /// The reflect program's textures, each of one level: the normal map (LINEAR, REPEAT) and
    /// the environment cube (LINEAR).
    pub fn reflect(normal_map: &'a Texture2d, cube: &'a CubeMap) -> Self {
        Self {
            stage0: Some(normal_map),
            mag: None,
            cube: Some(cube),
            env: None,
            stage0_filter: Filter::Linear,
            env_filter: Filter::Linear,
            cube_filter: Filter::Linear,
            stage0_wrap: Wrap::Repeat,
            env_wrap: Wrap::ClampToEdge,
            levels: Levels::default(),
        }
    }
}

impl Levels<'_> {
    /// Whether any lookup has more than one level to read.
    pub fn any(&self) -> bool {
        self.stage0.len() > 1 || self.env.len() > 1 || self.cube.len() > 1
    }
}

/// The program's constant state: what glTexEnv set in 2001, push constants here.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// The paper's technique, which fixes the stage program.
    pub technique: Technique,
    /// The normal map's format and decode (reflect).
    pub normal_format: NormalFormat,
    /// OFFSET_TEXTURE_MATRIX_NV (a1, a2, a3, a4).
    pub offset_matrix: [f32; 4],
    /// OFFSET_TEXTURE_2D_SCALE_NV's scale.
    pub mag_scale: f32,
    /// OFFSET_TEXTURE_2D_SCALE_NV's bias.
    pub mag_bias: f32,
    /// The formulation of the reflect stage the GPU program uses.
    pub reflect_form: crate::program::ReflectForm,
    /// Which stages divide by q.
    pub projective: crate::program::Projective,
    /// How the dependent lookups take their LOD.
    pub lod: crate::program::LodMode,
}

impl Params {
    /// The technique's program with neutral state: the identity offset matrix, MAG scale 1 and
    /// bias 0, the division form of the reflection, no projective stage, implicit LOD.
    pub fn new(technique: Technique, normal_format: NormalFormat) -> Self {
        Self {
            technique,
            normal_format,
            offset_matrix: [1.0, 0.0, 0.0, 1.0],
            mag_scale: 1.0,
            mag_bias: 0.0,
            reflect_form: crate::program::ReflectForm::Division,
            projective: crate::program::Projective::default(),
            lod: crate::program::LodMode::Implicit,
        }
    }

    /// The exact program: the truth uses the division form (every formulation has the same
    /// direction in exact arithmetic).
    pub fn truth(self) -> Self {
        Self {
            reflect_form: crate::program::ReflectForm::Division,
            ..self
        }
    }
}

/// Filter footprints fixed by the caller instead of computed from the coordinates, and the
/// image level d' each lookup reads where its texture has a chain (0, the base level, by
/// default; `reference::mip_image` sets them from the quad).
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleChoice {
    /// Stage 0's bilinear footprint, where fixed.
    pub stage0: Option<(Axis, Axis)>,
    /// The image level d' stage 0 reads.
    pub stage0_level: f64,
    /// The image level d' the dependent lookup reads.
    pub dependent_level: f64,
}

/// A lookup on the chain `levels` at image level d' = `level` (Vulkan "Image Level(s)
/// Selection" and "Texel Mipmap Filtering"): NEAREST the preferred rounding, LINEAR the
/// blend of the two levels around it.
pub(super) fn mip_fetch<T>(
    levels: &[T],
    mode: MipMode,
    level: f64,
    fetch: impl Fn(&T) -> [f64; 4],
) -> [f64; 4] {
    let q = levels.len() - 1;
    if q == 0 {
        return fetch(&levels[0]);
    }
    let d = level.clamp(0.0, q as f64);
    match mode {
        MipMode::Nearest => fetch(&levels[((d + 0.5).ceil() - 1.0).max(0.0) as usize]),
        MipMode::Linear => {
            let hi = d.floor() as usize;
            let delta = d - hi as f64;
            let a = fetch(&levels[hi]);
            if delta == 0.0 {
                return a;
            }
            let b = fetch(&levels[(hi + 1).min(q)]);
            std::array::from_fn(|c| a[c] + (b[c] - a[c]) * delta)
        }
    }
}

/// A texture's levels: its chain where the scene has one, or itself alone.
pub fn levels_of<'t, T>(one: &'t T, chain: &'t [T]) -> &'t [T] {
    if chain.is_empty() {
        std::slice::from_ref(one)
    } else {
        chain
    }
}

/// Every intermediate value of a program at one fragment; the fields a technique does not
/// compute stay zero.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct StageValues {
    /// The filtered stage-0 texel.
    pub texel: [f64; 4],
    /// The decoded stage-0 operand (normal, or (ds, dt, 1)).
    pub n: [f64; 3],
    /// The DOT_PRODUCT results.
    pub n_prime: [f64; 3],
    /// e = (q1, q2, q3).
    pub e: [f64; 3],
    /// The cube-map direction (reflect, per-vertex).
    pub r: [f64; 3],
    /// The dependent 2D coordinates (offset, dot-texture-2d).
    pub st_prime: [f64; 2],
    /// The OFFSET_TEXTURE_2D_SCALE factor.
    pub scale: f64,
    /// The cube face the lookup selected (Vulkan order +X -X +Y -Y +Z -Z).
    pub face: usize,
    /// The coordinates on that face.
    pub face_st: [f64; 2],
    /// The program's colour, RGBA.
    pub color: [f64; 4],
    /// The seamless cube footprint needed a corner texel.
    pub corner: bool,
}

fn fetch_2d(
    tex: &Texture2d,
    wrap: Wrap,
    filter: Filter,
    st: [f64; 2],
    fixed: Option<(Axis, Axis)>,
) -> [f64; 4] {
    match filter {
        Filter::Linear => {
            let (sa, ta) = fixed.unwrap_or((
                Axis::linear(st[0], tex.width),
                Axis::linear(st[1], tex.height),
            ));
            sample::texture2d_linear(tex, wrap, sa, ta)
        }
        Filter::Nearest => sample::texture2d_nearest(tex, wrap, st[0], st[1]),
    }
}

/// TEXTURE_CUBE_MAP at direction r: (colour, face, face coordinates, corner).
fn fetch_cube(cube: &CubeMap, filter: Filter, r: [f64; 3]) -> ([f64; 4], usize, [f64; 2], bool) {
    let face = crate::texture::select_face(r);
    let st = crate::texture::face_coords(face, r);
    let (color, corner) = match filter {
        Filter::Linear => sample::cube_linear(
            cube,
            face,
            Axis::linear(st[0], cube.size),
            Axis::linear(st[1], cube.size),
        ),
        Filter::Nearest => (sample::cube_nearest(cube, face, st), false),
    };
    (color, face, st, corner)
}

/// The stage-0 operand of the 2D techniques: (ds, dt) or (ds, dt, 1), signed, as filtered.
pub(super) fn signed_operand<T: Real>(texel: [f64; 4]) -> [T; 3] {
    [T::of(texel[0]), T::of(texel[1]), T::of(texel[2])]
}

pub(super) fn present<'a, T>(t: Option<&'a T>, what: &str) -> &'a T {
    t.unwrap_or_else(|| panic!("the program needs the {what} texture: set it in `Textures`"))
}

/// Runs the program on one fragment's interpolated texture coordinates.
pub fn shade<T: Real>(
    params: &Params,
    tex: &Textures,
    tc: &[[f64; 4]; 4],
    choice: &SampleChoice,
) -> StageValues {
    let mut v = StageValues::default();
    // Stage 0 is a TEXTURE_2D fetch in every program but per-vertex.
    let st0 = stages::projected::<T>(tc[0], params.projective.stage0);
    let stage0_fetch = |one: Option<&Texture2d>, chain: &[Texture2d], what: &str| {
        mip_fetch(
            levels_of(present(one, what), chain),
            tex.levels.stage0_mip,
            choice.stage0_level,
            |t| fetch_2d(t, tex.stage0_wrap, tex.stage0_filter, st0, choice.stage0),
        )
    };
    if params.technique != Technique::PerVertex {
        v.texel = stage0_fetch(tex.stage0, tex.levels.stage0, "stage-0");
    }
    let to64 = |a: [T; 3]| a.map(Into::into);
    // The 2D environment fetch of the offset techniques' last stage (CLAMP_TO_EDGE).
    let env_fetch = |st: [f64; 2]| {
        mip_fetch(
            levels_of(present(tex.env, "environment"), tex.levels.env),
            tex.levels.env_mip,
            choice.dependent_level,
            |t| fetch_2d(t, tex.env_wrap, tex.env_filter, st, None),
        )
    };
    let cube_fetch = |r: [f64; 3]| {
        let cubes = levels_of(present(tex.cube, "cube"), tex.levels.cube);
        let (_, face, st, corner) = fetch_cube(&cubes[0], tex.cube_filter, r);
        let color = mip_fetch(cubes, tex.levels.cube_mip, choice.dependent_level, |c| {
            fetch_cube(c, tex.cube_filter, r).0
        });
        (color, face, st, corner)
    };
    match params.technique {
        Technique::Reflect => {
            let n = decode_normal::<T>(params.normal_format, v.texel);
            let n_prime = [
                stages::dot_product(tc[1], n),
                stages::dot_product(tc[2], n),
                stages::dot_product(tc[3], n),
            ];
            let e = [T::of(tc[1][3]), T::of(tc[2][3]), T::of(tc[3][3])];
            let r = stages::reflect_by_form(params.reflect_form, n_prime, e);
            (v.n, v.n_prime, v.e, v.r) = (to64(n), to64(n_prime), to64(e), to64(r));
            (v.color, v.face, v.face_st, v.corner) = cube_fetch(v.r);
        }
        Technique::PerVertex => {
            v.r = [tc[0][0], tc[0][1], tc[0][2]].map(|c| T::of(c).into());
            (v.color, v.face, v.face_st, v.corner) = cube_fetch(v.r);
        }
        Technique::Offset | Technique::OffsetScale => {
            let op = signed_operand::<T>(v.texel);
            let base = stages::projected::<T>(tc[1], params.projective.offset);
            let st = stages::offset_coords(base, params.offset_matrix, [op[0], op[1]]);
            v.n = to64(op);
            v.st_prime = st.map(Into::into);
            v.color = env_fetch(v.st_prime);
            if params.technique == Technique::OffsetScale {
                let mag = stage0_fetch(tex.mag, tex.levels.mag, "mag")[0];
                let scale = stages::offset_scale(T::of(mag), params.mag_scale, params.mag_bias);
                v.scale = scale.into();
                for c in 0..3 {
                    v.color[c] = (T::of(v.color[c]) * scale).into();
                }
            }
        }
        Technique::DotTexture2d => {
            let op = signed_operand::<T>(v.texel);
            let d = [
                stages::dot_product(tc[1], op),
                stages::dot_product(tc[2], op),
            ];
            v.n = to64(op);
            v.n_prime = [d[0].into(), d[1].into(), 0.0];
            v.st_prime = [v.n_prime[0], v.n_prime[1]];
            v.color = env_fetch(v.st_prime);
        }
    }
    v
}
