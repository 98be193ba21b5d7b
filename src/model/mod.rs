//! The CPU texture-shader model: the scene's own program, per fragment. It never touches Vulkan.
//!
//! The stage arithmetic is generic over the float type: `f32` mirrors the GLSL's order of
//! operations (the reference image), `f64` is the truth. Sampling is done in f64 with explicit
//! filter weights, so the verifier can evaluate the weight extremes an implementation may use.

pub mod raster;
pub mod sample;

use num_traits::Float;

use crate::program::{Program, Stage};
use crate::scene::Vertex;
use crate::texture::{CubeMap, NormalFormat, Texture2d};
use raster::{interpolate, Fragment, Raster};
use sample::Axis;

/// The float types the stage arithmetic runs in.
pub trait Real: Float + From<f32> + Into<f64> + std::fmt::Debug {
    fn of(v: f64) -> Self;
}
impl Real for f32 {
    fn of(v: f64) -> Self {
        v as f32
    }
}
impl Real for f64 {
    fn of(v: f64) -> Self {
        v
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    Nearest,
    Linear,
}

impl Filter {
    pub fn name(self) -> &'static str {
        match self {
            Filter::Nearest => "nearest",
            Filter::Linear => "linear",
        }
    }
}

/// What the model reads: the textures of the scene's stages and how they are filtered.
pub struct Textures<'a> {
    pub stage0: &'a Texture2d,
    pub cube: &'a CubeMap,
    pub filter: Filter,
}

/// Filter footprints fixed by the caller instead of computed from the coordinates; `None`
/// means "as the coordinates give them".
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleChoice {
    pub stage0: Option<(Axis, Axis)>,
    pub face: Option<usize>,
    pub cube: Option<(Axis, Axis)>,
}

/// Every intermediate value of the true-reflective program at one fragment.
#[derive(Clone, Copy, Debug)]
pub struct StageValues {
    /// The filtered stage-0 texel.
    pub texel: [f64; 4],
    /// The decoded normal-map normal n.
    pub n: [f64; 3],
    /// n' = the three DOT_PRODUCT results.
    pub n_prime: [f64; 3],
    /// e = (q1, q2, q3).
    pub e: [f64; 3],
    /// R, the cube-map direction.
    pub r: [f64; 3],
    pub face: usize,
    pub face_st: [f64; 2],
    pub color: [f64; 4],
    /// The seamless footprint needed a cube corner texel.
    pub corner: bool,
}

fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    // GLSL dot, left to right; the spec allows any summation order, which the tolerance covers.
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Stage 0's dot-product operand: EXPAND_NORMAL for RGB8, the rebuilt z for signed HILO16.
pub fn decode_normal<T: Real>(format: NormalFormat, texel: [f64; 4]) -> [T; 3] {
    let c = texel.map(T::of);
    let one = T::one();
    let two = one + one;
    match format {
        NormalFormat::Rgb8 => [two * c[0] - one, two * c[1] - one, two * c[2] - one],
        NormalFormat::Hilo16 => {
            let (hi, lo) = (c[0], c[1]);
            [hi, lo, (one - hi * hi - lo * lo).max(T::zero()).sqrt()]
        }
    }
}

/// DOT_PRODUCT_REFLECT_CUBE_MAP_NV, as glsl/include/texture_shader.glsl writes it.
pub fn reflect_cube_dir<T: Real>(n: [T; 3], e: [T; 3]) -> [T; 3] {
    let two = T::one() + T::one();
    let k = two * dot(n, e) / dot(n, n);
    [k * n[0] - e[0], k * n[1] - e[1], k * n[2] - e[2]]
}

/// Runs the scene's program on one fragment's interpolated texture coordinates.
pub fn shade<T: Real>(
    program: &Program,
    format: NormalFormat,
    tex: &Textures,
    tc: &[[f64; 4]; 4],
    choice: &SampleChoice,
) -> StageValues {
    debug_assert_eq!(
        *program,
        Program::TRUE_REFLECTIVE,
        "the model implements only this program"
    );
    debug_assert!(matches!(program.stages[3], Stage::DotProductReflectCubeMap));
    // Stage 0, TEXTURE_2D; q0 = 1 in every scene, so s/q, t/q = s, t.
    let (s, t) = (tc[0][0], tc[0][1]);
    let texel = match tex.filter {
        Filter::Linear => {
            let (sa, ta) = choice.stage0.unwrap_or((
                Axis::linear(s, tex.stage0.width),
                Axis::linear(t, tex.stage0.height),
            ));
            sample::texture2d_linear(tex.stage0, sa, ta)
        }
        Filter::Nearest => sample::texture2d_nearest(tex.stage0, s, t),
    };
    let n = decode_normal::<T>(format, texel);

    // Stages 1..3: DOT_PRODUCT rows and the q coordinates.
    let row = |i: usize| [T::of(tc[i][0]), T::of(tc[i][1]), T::of(tc[i][2])];
    let n_prime = [dot(row(1), n), dot(row(2), n), dot(row(3), n)];
    let e = [T::of(tc[1][3]), T::of(tc[2][3]), T::of(tc[3][3])];
    let r = reflect_cube_dir(n_prime, e);

    let r64 = r.map(Into::into);
    let face = choice.face.unwrap_or_else(|| sample::select_face(r64));
    let face_st = sample::face_coords(face, r64);
    let (color, corner) = match tex.filter {
        Filter::Linear => {
            let (sa, ta) = choice.cube.unwrap_or((
                Axis::linear(face_st[0], tex.cube.size),
                Axis::linear(face_st[1], tex.cube.size),
            ));
            sample::cube_linear(tex.cube, face, sa, ta)
        }
        Filter::Nearest => (sample::cube_nearest(tex.cube, face, face_st), false),
    };
    StageValues {
        texel,
        n: n.map(Into::into),
        n_prime: n_prime.map(Into::into),
        e: e.map(Into::into),
        r: r64,
        face,
        face_st,
        color,
        corner,
    }
}

/// A colour range a conformant implementation may produce at a pixel, or anything.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    Range { lo: [f64; 4], hi: [f64; 4] },
    Any,
}

/// What the verifier may vary, all from device limits or the spec's arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct Precision {
    /// subPixelPrecisionBits: where a vertex may land, hence where attributes are evaluated.
    pub sub_pixel_bits: u32,
    /// subTexelPrecisionBits: filter weights may snap to this many fractional bits either way.
    pub sub_texel_bits: u32,
    /// Relative error of the reflection direction from fp32 arithmetic (see `direction_error`).
    pub direction_relative_error: f64,
}

impl Precision {
    pub fn for_device(sub_pixel_bits: u32, sub_texel_bits: u32) -> Self {
        Self {
            sub_pixel_bits,
            sub_texel_bits,
            direction_relative_error: direction_error(),
        }
    }
}

/// Relative error budget of R in fp32: the decode (2 ops), three dot products (5 ops each,
/// any order), the reflect formula (two dots, a multiply, a 2.5 ULP division, a multiply and a
/// subtract) - about 20 rounding steps of 2^-24 each, 2^-19.7, rounded up to 2^-18 to cover the
/// cancellation between k n and e at moderate conditioning. Within that band the face and the
/// face coordinates are both in doubt (Vulkan "Cube Map Face Selection": ties are
/// implementation-defined).
pub fn direction_error() -> f64 {
    2f64.powi(-18)
}

/// The model's frame: the reference image (f32 mirror), the truth (f64) and, per pixel, enough
/// to verify a result pixel that misses the reference.
pub struct ModelFrame<'a> {
    pub width: u32,
    pub height: u32,
    pub reference: Vec<u8>,
    pub truth: Vec<u8>,
    pub clear: [f64; 4],
    raster: Raster,
    vertices: &'a [Vertex],
    program: Program,
    format: NormalFormat,
    textures: Textures<'a>,
    precision: Precision,
}

pub fn to_unorm8(c: [f64; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

impl<'a> ModelFrame<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        vertices: &'a [Vertex],
        indices: &[u32],
        width: u32,
        height: u32,
        program: Program,
        format: NormalFormat,
        textures: Textures<'a>,
        precision: Precision,
        clear: [f64; 4],
    ) -> Self {
        // An edge within one sub-pixel unit of a pixel centre may fall either way: the two
        // vertices of an edge each round by up to half a unit when snapped.
        let edge_epsilon = 2f64.powi(-(precision.sub_pixel_bits as i32));
        let raster = Raster::new(
            vertices,
            indices,
            width,
            height,
            precision.sub_pixel_bits,
            true,
            edge_epsilon,
        );
        let mut reference = Vec::with_capacity((width * height * 4) as usize);
        let mut truth = Vec::with_capacity((width * height * 4) as usize);
        for y in 0..height {
            for x in 0..width {
                let (r, t) = match raster.at(x, y).nominal {
                    Some(f) => {
                        let tc = interpolate(vertices, &raster.triangles[f.triangle], f.bary);
                        let c32 = shade::<f32>(
                            &program,
                            format,
                            &textures,
                            &tc,
                            &SampleChoice::default(),
                        );
                        let c64 = shade::<f64>(
                            &program,
                            format,
                            &textures,
                            &tc,
                            &SampleChoice::default(),
                        );
                        (c32.color, c64.color)
                    }
                    None => (clear, clear),
                };
                reference.extend_from_slice(&to_unorm8(r));
                truth.extend_from_slice(&to_unorm8(t));
            }
        }
        Self {
            width,
            height,
            reference,
            truth,
            clear,
            raster,
            vertices,
            program,
            format,
            textures,
            precision,
        }
    }

    /// The stage values of the fragment this model keeps at (x, y), if any.
    pub fn stages_at(&self, x: u32, y: u32) -> Option<StageValues> {
        let f = self.raster.at(x, y).nominal?;
        let tc = interpolate(self.vertices, &self.raster.triangles[f.triangle], f.bary);
        Some(shade::<f32>(
            &self.program,
            self.format,
            &self.textures,
            &tc,
            &SampleChoice::default(),
        ))
    }

    /// Every outcome a conformant implementation may produce at (x, y): one per candidate
    /// fragment (either triangle near an edge), plus the clear colour where coverage is in
    /// doubt. Each outcome is the hull over the filter-weight extremes and candidate faces.
    pub fn candidates(&self, x: u32, y: u32) -> Vec<Expect> {
        let cov = self.raster.at(x, y);
        let mut out = Vec::new();
        if cov.background_possible {
            out.push(Expect::Range {
                lo: self.clear,
                hi: self.clear,
            });
        }
        for f in cov.nominal.iter().chain(&cov.alternatives) {
            out.push(self.fragment_outcome(f, x, y));
        }
        out
    }

    fn fragment_outcome(&self, f: &Fragment, x: u32, y: u32) -> Expect {
        let tri = &self.raster.triangles[f.triangle];
        let tc = interpolate(self.vertices, tri, f.bary);
        // How far stage-0 coordinates move when the evaluation point moves by one sub-pixel
        // unit (vertex snapping) plus 4 ULP of fp32 interpolation, in texels.
        let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        let at = |dx: f64, dy: f64| {
            tri.fragment_at(f.triangle, px + dx, py + dy)
                .map(|g| interpolate(self.vertices, tri, g.bary)[0])
                .unwrap_or(tc[0])
        };
        let (ddx, ddy) = (at(1.0, 0.0), at(0.0, 1.0));
        let unit = 2f64.powi(-(self.precision.sub_pixel_bits as i32));
        let delta = |c: usize| {
            let slope = (ddx[c] - tc[0][c]).abs() + (ddy[c] - tc[0][c]).abs();
            slope * unit + 4.0 * f64::from(f32::EPSILON) * tc[0][c].abs().max(1.0)
        };
        let bits = self.precision.sub_texel_bits;
        let tex0 = self.textures.stage0;
        let axes = |coord: f64, d: f64, size: u32| {
            [
                Axis::linear(coord - d, size).snapped(bits, false),
                Axis::linear(coord + d, size).snapped(bits, true),
            ]
        };

        // Stage 0: the filtered texel's range over the weight extremes, widened by one step of
        // the texture format (a filtered 8-bit texel may itself be rounded to 8 bits, as
        // lavapipe's fixed-point path does; CTS LookupPrecision::colorThreshold).
        let mut texel_lo = [f64::INFINITY; 4];
        let mut texel_hi = [f64::NEG_INFINITY; 4];
        let mut widen = |v: [f64; 4]| {
            for k in 0..4 {
                texel_lo[k] = texel_lo[k].min(v[k]);
                texel_hi[k] = texel_hi[k].max(v[k]);
            }
        };
        match self.textures.filter {
            Filter::Linear => {
                for sa in axes(tc[0][0], delta(0), tex0.width) {
                    for ta in axes(tc[0][1], delta(1), tex0.height) {
                        widen(sample::texture2d_linear(tex0, sa, ta));
                    }
                }
            }
            Filter::Nearest => {
                let (ds, dt) = (
                    delta(0) / f64::from(tex0.width),
                    delta(1) / f64::from(tex0.height),
                );
                for (s, t) in [(-ds, -dt), (-ds, dt), (ds, -dt), (ds, dt)] {
                    widen(sample::texture2d_nearest(tex0, tc[0][0] + s, tc[0][1] + t));
                }
            }
        }
        let step = tex0.format.step();
        let channels = match self.format {
            NormalFormat::Rgb8 => 3,
            NormalFormat::Hilo16 => 2,
        };

        // R at every corner of the texel box: R is smooth, and over a box this small its
        // linearisation error is second order in the box size.
        let mut directions = Vec::with_capacity(1 << channels);
        for corner in 0..(1u32 << channels) {
            let mut texel = texel_lo;
            for k in 0..channels {
                texel[k] = if corner & (1 << k) != 0 {
                    texel_hi[k] + step
                } else {
                    texel_lo[k] - step
                };
            }
            let n = decode_normal::<f32>(self.format, texel);
            let row = |i: usize| [tc[i][0] as f32, tc[i][1] as f32, tc[i][2] as f32];
            let n_prime = [dot(row(1), n), dot(row(2), n), dot(row(3), n)];
            let e = [tc[1][3] as f32, tc[2][3] as f32, tc[3][3] as f32];
            directions.push(reflect_cube_dir(n_prime, e).map(f64::from));
        }

        // Every face some direction of the box may select, and on each face the range of face
        // coordinates the box covers, widened by the fp32 error of R.
        let err = self.precision.direction_relative_error;
        let mut faces: Vec<usize> = Vec::new();
        for r in &directions {
            for f in sample::candidate_faces(*r, err) {
                if !faces.contains(&f) {
                    faces.push(f);
                }
            }
        }
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut any = false;
        for face in faces {
            let mut s_range = [f64::INFINITY, f64::NEG_INFINITY];
            let mut t_range = [f64::INFINITY, f64::NEG_INFINITY];
            for r in &directions {
                let (sc, tc_, ma) = sample::face_components(face, *r);
                let on_side = sample::major_sign_matches(face, *r) && ma > 0.0;
                let st = if on_side {
                    [0.5 * sc / ma + 0.5, 0.5 * tc_ / ma + 0.5]
                } else {
                    [f64::NAN; 2]
                };
                for (range, v) in [(&mut s_range, st[0]), (&mut t_range, st[1])] {
                    if v.is_nan() {
                        // Behind this face's plane: the box reaches the whole face.
                        *range = [0.0, 1.0];
                    } else {
                        range[0] = range[0].min((v - err).max(0.0));
                        range[1] = range[1].max((v + err).min(1.0));
                    }
                }
            }
            let (c_lo, c_hi, corner) = sample::cube_range(
                self.textures.cube,
                face,
                s_range,
                t_range,
                self.textures.filter,
            );
            any |= corner;
            for k in 0..4 {
                lo[k] = lo[k].min(c_lo[k]);
                hi[k] = hi[k].max(c_hi[k]);
            }
        }
        if any {
            Expect::Any
        } else {
            Expect::Range { lo, hi }
        }
    }
}
