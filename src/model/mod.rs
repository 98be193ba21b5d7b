//! The CPU texture-shader model: the scene's own program, per fragment. It never touches Vulkan.
//!
//! The stage arithmetic ([`stages`]) is generic over the float type: `f32` mirrors the GLSL's
//! order of operations (the reference image), `f64` is the truth. Sampling ([`sample`]) is done
//! in f64 with explicit filter weights, so the verifier can evaluate the weight extremes an
//! implementation may use.

pub mod bounds;
pub mod interval;
pub mod raster;
pub mod sample;
pub mod stages;

use crate::program::Technique;
use crate::scene::Vertex;
use crate::texture::{CubeMap, NormalFormat, Texture2d};
use raster::{interpolate, Fragment, Raster, ScreenTriangle};
use sample::{Axis, Wrap};
pub use stages::{decode_normal, reflect_cube_dir, Real};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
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

/// The textures the program's stages fetch; which ones are present depends on the technique.
#[derive(Clone, Copy)]
pub struct Textures<'a> {
    /// Stage 0's 2D map (normal map, DSDT, or (ds, dt, 1)); REPEAT.
    pub stage0: Option<&'a Texture2d>,
    /// The MAG channel of DSDT_MAG, sampled with stage 0's coordinates; REPEAT.
    pub mag: Option<&'a Texture2d>,
    pub cube: Option<&'a CubeMap>,
    /// The 2D environment map of the offset techniques; CLAMP_TO_EDGE.
    pub env: Option<&'a Texture2d>,
    pub filter: Filter,
}

/// The program's constant state: what glTexEnv set in 2001, push constants here.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    pub technique: Technique,
    pub normal_format: NormalFormat,
    /// OFFSET_TEXTURE_MATRIX_NV (a1, a2, a3, a4).
    pub offset_matrix: [f32; 4],
    pub mag_scale: f32,
    pub mag_bias: f32,
    /// The formulation of the reflect stage the GPU program uses.
    pub reflect_form: crate::program::ReflectForm,
}

impl Params {
    /// The exact program: the truth uses the division form (every formulation has the same
    /// direction in exact arithmetic).
    pub fn truth(self) -> Self {
        Self {
            reflect_form: crate::program::ReflectForm::Division,
            ..self
        }
    }
}

/// Filter footprints fixed by the caller instead of computed from the coordinates.
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleChoice {
    pub stage0: Option<(Axis, Axis)>,
}

/// Every intermediate value of a program at one fragment; the fields a technique does not
/// compute stay zero.
#[derive(Clone, Copy, Debug, Default)]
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
    pub face: usize,
    pub face_st: [f64; 2],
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
    let face = sample::select_face(r);
    let st = sample::face_coords(face, r);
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
fn signed_operand<T: Real>(texel: [f64; 4]) -> [T; 3] {
    [T::of(texel[0]), T::of(texel[1]), T::of(texel[2])]
}

fn present<'a, T>(t: Option<&'a T>, what: &str) -> &'a T {
    t.unwrap_or_else(|| panic!("the program needs the {what} texture; Prepared provides it"))
}

/// Runs the program on one fragment's interpolated texture coordinates.
pub fn shade<T: Real>(
    params: &Params,
    tex: &Textures,
    tc: &[[f64; 4]; 4],
    choice: &SampleChoice,
) -> StageValues {
    let mut v = StageValues::default();
    // Stage 0 is a TEXTURE_2D fetch in every program but per-vertex; q0 = 1, so s/q = s.
    let st0 = [tc[0][0], tc[0][1]];
    if params.technique != Technique::PerVertex {
        v.texel = fetch_2d(
            present(tex.stage0, "stage-0"),
            Wrap::Repeat,
            tex.filter,
            st0,
            choice.stage0,
        );
    }
    let to64 = |a: [T; 3]| a.map(Into::into);
    // The 2D environment fetch of the offset techniques' last stage (CLAMP_TO_EDGE).
    let env_fetch = |st: [f64; 2]| {
        fetch_2d(
            present(tex.env, "environment"),
            Wrap::ClampToEdge,
            tex.filter,
            st,
            None,
        )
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
            (v.color, v.face, v.face_st, v.corner) =
                fetch_cube(present(tex.cube, "cube"), tex.filter, v.r);
        }
        Technique::PerVertex => {
            v.r = [tc[0][0], tc[0][1], tc[0][2]].map(|c| T::of(c).into());
            (v.color, v.face, v.face_st, v.corner) =
                fetch_cube(present(tex.cube, "cube"), tex.filter, v.r);
        }
        Technique::Offset | Technique::OffsetScale => {
            let op = signed_operand::<T>(v.texel);
            let st =
                stages::offset_coords([tc[1][0], tc[1][1]], params.offset_matrix, [op[0], op[1]]);
            v.n = to64(op);
            v.st_prime = st.map(Into::into);
            v.color = env_fetch(v.st_prime);
            if params.technique == Technique::OffsetScale {
                let mag = fetch_2d(
                    present(tex.mag, "mag"),
                    Wrap::Repeat,
                    tex.filter,
                    st0,
                    choice.stage0,
                )[0];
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
    /// Relative error of a dependent coordinate from fp32 arithmetic (see `coordinate_error`).
    pub coordinate_relative_error: f64,
}

impl Precision {
    pub fn for_device(sub_pixel_bits: u32, sub_texel_bits: u32) -> Self {
        Self {
            sub_pixel_bits,
            sub_texel_bits,
            coordinate_relative_error: coordinate_error(),
        }
    }
}

/// Relative error budget of a dependent coordinate in fp32. The longest chain, R: the decode
/// (2 ops), three dot products (5 ops each, any order), the reflect formula (two dots, a
/// multiply, a 2.5 ULP division, a multiply and a subtract) - about 20 rounding steps of
/// 2^-24, 2^-19.7, rounded up to 2^-18 to cover the cancellation between k n and e at moderate
/// conditioning. Within that band the face and the face coordinates are in doubt (Vulkan
/// "Cube Map Face Selection": ties are implementation-defined).
pub fn coordinate_error() -> f64 {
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
    params: Params,
    textures: Textures<'a>,
    precision: Precision,
}

pub fn to_unorm8(c: [f64; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// The geometry a frame is drawn from.
pub struct Geometry<'a> {
    pub vertices: &'a [Vertex],
    pub indices: &'a [u32],
    pub width: u32,
    pub height: u32,
    pub cull_back: bool,
}

impl<'a> ModelFrame<'a> {
    pub fn new(
        geometry: Geometry<'a>,
        params: Params,
        textures: Textures<'a>,
        precision: Precision,
        clear: [f64; 4],
    ) -> Self {
        let Geometry {
            vertices,
            indices,
            width,
            height,
            cull_back,
        } = geometry;
        // An edge within two sub-pixel units of a pixel centre may fall either way: the spec
        // leaves the snapping rule open (round or truncate: up to one unit per vertex), and an
        // implementation's f32 viewport transform may land on the other side of a rounding
        // boundary than this model's, which moves a vertex by one more unit.
        let edge_epsilon = 2.0 * 2f64.powi(-(precision.sub_pixel_bits as i32));
        let raster = Raster::new(
            vertices,
            indices,
            width,
            height,
            precision.sub_pixel_bits,
            cull_back,
            edge_epsilon,
        );
        let mut reference = Vec::with_capacity((width * height * 4) as usize);
        let mut truth = Vec::with_capacity((width * height * 4) as usize);
        for y in 0..height {
            for x in 0..width {
                let (r, t) = match raster.at(x, y).nominal {
                    Some(f) => {
                        let tc = interpolate(vertices, &raster.triangles[f.triangle], f.bary);
                        let none = SampleChoice::default();
                        (
                            shade::<f32>(&params, &textures, &tc, &none).color,
                            shade::<f64>(&params.truth(), &textures, &tc, &none).color,
                        )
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
            params,
            textures,
            precision,
        }
    }

    /// The interpolated texture coordinates of the fragment kept at (x, y), if any.
    fn nominal_coordinates(&self, x: u32, y: u32) -> Option<[[f64; 4]; 4]> {
        let f = self.raster.at(x, y).nominal?;
        Some(interpolate(
            self.vertices,
            &self.raster.triangles[f.triangle],
            f.bary,
        ))
    }

    /// The exact (f64) stage values at (x, y), if a fragment is kept there.
    pub fn truth_at(&self, x: u32, y: u32) -> Option<StageValues> {
        let tc = self.nominal_coordinates(x, y)?;
        Some(shade::<f64>(
            &self.params.truth(),
            &self.textures,
            &tc,
            &SampleChoice::default(),
        ))
    }

    /// The CPU model's own throughput: covered pixels shaded per second (f32 mirror, the
    /// reference image's work) on `threads` threads, and how many pixels that was.
    pub fn shading_rate(&self, threads: usize) -> (f64, usize) {
        use rayon::prelude::*;
        let covered: Vec<(usize, Fragment)> = self
            .raster
            .pixels
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.nominal.map(|f| (i, f)))
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let start = std::time::Instant::now();
        let sum: f64 = pool.install(|| {
            covered
                .par_iter()
                .map(|(_, f)| {
                    let tc = interpolate(self.vertices, &self.raster.triangles[f.triangle], f.bary);
                    shade::<f32>(&self.params, &self.textures, &tc, &SampleChoice::default()).color
                        [0]
                })
                .sum()
        });
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        std::hint::black_box(sum);
        (covered.len() as f64 / seconds / 1e6, covered.len())
    }

    /// The stage values of the fragment this model keeps at (x, y), if any.
    pub fn stages_at(&self, x: u32, y: u32) -> Option<StageValues> {
        let tc = self.nominal_coordinates(x, y)?;
        Some(shade::<f32>(
            &self.params,
            &self.textures,
            &tc,
            &SampleChoice::default(),
        ))
    }

    /// Every outcome a conformant implementation may produce at (x, y): one per candidate
    /// fragment (either triangle near an edge), plus the clear colour where coverage is in
    /// doubt.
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

    /// The texture coordinates where an implementation may evaluate the attributes: at the
    /// pixel centre and the four corners of a square of one sub-pixel unit around it, each with
    /// the attribute planes set up from the snapped vertices and from the exact ones.
    fn jittered_coordinates(
        &self,
        tri: &ScreenTriangle,
        f: &Fragment,
        x: u32,
        y: u32,
    ) -> Vec<[[f64; 4]; 4]> {
        let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        let u = 2f64.powi(-(self.precision.sub_pixel_bits as i32));
        let mut out = vec![interpolate(self.vertices, tri, f.bary)];
        for (dx, dy) in [(0.0, 0.0), (-u, -u), (u, -u), (-u, u), (u, u)] {
            if let Some(g) = tri.fragment_at(f.triangle, px + dx, py + dy) {
                out.push(interpolate(self.vertices, tri, g.bary));
            }
            if let Some(bary) = tri.exact_bary(px + dx, py + dy) {
                out.push(interpolate(self.vertices, tri, bary));
            }
        }
        out
    }

    /// The per-channel range of stage 0's filtered texel (and of MAG) over every place the
    /// attributes may be evaluated (the bounding box of `tcs`, plus 4 ULP of fp32
    /// interpolation), widened by one step of the texture format: a filtered texel may be
    /// rounded to the format's precision (lavapipe's 8-bit filter path is; CTS
    /// LookupPrecision::colorThreshold).
    ///
    /// Inside one bilinear quad the filtered value is bilinear in the weights, so its extremes
    /// over the box are at the box's corners, with weights snapped down at the low corner and up
    /// at the high one (subTexelPrecisionBits). A box that spans several quads (a minified,
    /// aliasing map) gets the range of every texel it touches, as CTS computes candidate texels
    /// from coordinate bounds.
    fn stage0_box(&self, tex: &Texture2d, tcs: &[[[f64; 4]; 4]]) -> ([f64; 4], [f64; 4]) {
        let (lo, hi, _) = self.stage0_box_quads(tex, tcs);
        (lo, hi)
    }

    /// `stage0_box`, and whether the box stays within one bilinear quad.
    fn stage0_box_quads(
        &self,
        tex: &Texture2d,
        tcs: &[[[f64; 4]; 4]],
    ) -> ([f64; 4], [f64; 4], bool) {
        let bits = self.precision.sub_texel_bits;
        let ulp = |c: f64| 4.0 * f64::from(f32::EPSILON) * c.abs().max(1.0);
        let range = |k: usize| {
            let lo = tcs
                .iter()
                .map(|tc| tc[0][k] - ulp(tc[0][k]))
                .fold(f64::INFINITY, f64::min);
            let hi = tcs
                .iter()
                .map(|tc| tc[0][k] + ulp(tc[0][k]))
                .fold(f64::NEG_INFINITY, f64::max);
            [lo, hi]
        };
        let (s, t) = (range(0), range(1));
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut widen = |v: [f64; 4]| {
            for k in 0..4 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        };
        let (sa, ta) = (
            [
                Axis::linear(s[0], tex.width).snapped(bits, false),
                Axis::linear(s[1], tex.width).snapped(bits, true),
            ],
            [
                Axis::linear(t[0], tex.height).snapped(bits, false),
                Axis::linear(t[1], tex.height).snapped(bits, true),
            ],
        );
        let one_quad = sa[0].i0 == sa[1].i0 && ta[0].i0 == ta[1].i0;
        if self.textures.filter == Filter::Linear && one_quad {
            for a in sa {
                for b in ta {
                    widen(sample::texture2d_linear(tex, Wrap::Repeat, a, b));
                }
            }
        } else {
            let (l, h) = sample::texture2d_range(tex, Wrap::Repeat, self.textures.filter, s, t);
            widen(l);
            widen(h);
        }
        let step = tex.format.step();
        (lo.map(|v| v - step), hi.map(|v| v + step), one_quad)
    }

    fn fragment_outcome(&self, f: &Fragment, x: u32, y: u32) -> Expect {
        let tri = &self.raster.triangles[f.triangle];
        let tcs = self.jittered_coordinates(tri, f, x, y);
        let p = &self.params;
        // The corners of stage 0's texel box in the channels the program reads: the dependent
        // coordinates are smooth in the texel, and over a box this small their linearisation
        // error is second order in the box size.
        let corners = |tex: &Texture2d, channels: usize| {
            let (lo, hi) = self.stage0_box(tex, &tcs);
            (0..(1u32 << channels))
                .map(|corner| {
                    let mut texel = lo;
                    for k in 0..channels {
                        if corner & (1 << k) != 0 {
                            texel[k] = hi[k];
                        }
                    }
                    texel
                })
                .collect::<Vec<_>>()
        };
        match p.technique {
            Technique::Reflect => {
                let tex = present(self.textures.stage0, "stage-0");
                let (lo, hi, one_quad) = self.stage0_box_quads(tex, &tcs);
                if !one_quad {
                    // A box over several quads is too large for its corners to bound R (the map
                    // from texel to R is far from linear there): enclose R by interval
                    // arithmetic instead.
                    return self.cube_outcome_box(self.reflect_lookup_box(&tcs, lo, hi));
                }
                let channels = match p.normal_format {
                    NormalFormat::Rgb8 | NormalFormat::Rgba16f => 3,
                    NormalFormat::Hilo8 | NormalFormat::Hilo16 => 2,
                };
                let mut directions = Vec::new();
                for texel in corners(present(self.textures.stage0, "stage-0"), channels) {
                    let n = decode_normal::<f32>(p.normal_format, texel);
                    for tc in &tcs {
                        let n_prime = [
                            stages::dot_product(tc[1], n),
                            stages::dot_product(tc[2], n),
                            stages::dot_product(tc[3], n),
                        ];
                        let e = [tc[1][3] as f32, tc[2][3] as f32, tc[3][3] as f32];
                        directions.push(
                            stages::reflect_by_form(p.reflect_form, n_prime, e).map(f64::from),
                        );
                    }
                }
                self.cube_outcome(&directions)
            }
            Technique::PerVertex => {
                let directions: Vec<[f64; 3]> = tcs
                    .iter()
                    .map(|tc| [tc[0][0], tc[0][1], tc[0][2]])
                    .collect();
                self.cube_outcome(&directions)
            }
            Technique::Offset | Technique::OffsetScale => {
                let mut coords = Vec::new();
                for texel in corners(present(self.textures.stage0, "stage-0"), 2) {
                    for tc in &tcs {
                        let d = [texel[0] as f32, texel[1] as f32];
                        coords.push(
                            stages::offset_coords([tc[1][0], tc[1][1]], p.offset_matrix, d)
                                .map(f64::from),
                        );
                    }
                }
                let (mut lo, mut hi) = self.env_range(&coords);
                if p.technique == Technique::OffsetScale {
                    // The scale is monotone in mag, and every factor is >= 0.
                    let (mlo, mhi) = self.stage0_box(present(self.textures.mag, "mag"), &tcs);
                    let slo = stages::offset_scale(mlo[0], p.mag_scale, p.mag_bias);
                    let shi = stages::offset_scale(mhi[0], p.mag_scale, p.mag_bias);
                    for c in 0..3 {
                        lo[c] *= slo;
                        hi[c] *= shi;
                    }
                }
                Expect::Range { lo, hi }
            }
            Technique::DotTexture2d => {
                let mut coords = Vec::new();
                for texel in corners(present(self.textures.stage0, "stage-0"), 3) {
                    let op = signed_operand::<f32>(texel);
                    for tc in &tcs {
                        coords.push(
                            [
                                stages::dot_product(tc[1], op),
                                stages::dot_product(tc[2], op),
                            ]
                            .map(f64::from),
                        );
                    }
                }
                let (lo, hi) = self.env_range(&coords);
                Expect::Range { lo, hi }
            }
        }
    }

    /// The colour range of 2D environment fetches at any of `coords`, widened by their fp32
    /// error.
    fn env_range(&self, coords: &[[f64; 2]]) -> ([f64; 4], [f64; 4]) {
        let err = self.precision.coordinate_relative_error;
        let mut s = [f64::INFINITY, f64::NEG_INFINITY];
        let mut t = [f64::INFINITY, f64::NEG_INFINITY];
        for c in coords {
            let e = err * c[0].abs().max(c[1].abs()).max(1.0);
            s = [s[0].min(c[0] - e), s[1].max(c[0] + e)];
            t = [t[0].min(c[1] - e), t[1].max(c[1] + e)];
        }
        sample::texture2d_range(
            present(self.textures.env, "environment"),
            Wrap::ClampToEdge,
            self.textures.filter,
            s,
            t,
        )
    }

    /// The colour range of cube fetches at any direction of the box `b`: every face whose
    /// region the box reaches, and on each the range of face coordinates over the box (sc/|ma|
    /// is linear-fractional, so its extremes over a box on the face's side are at corners).
    fn cube_outcome_box(&self, b: interval::Iv3) -> Expect {
        if b.iter().all(|c| c.contains_zero())
            || b.iter().any(|c| !c.lo.is_finite() || !c.hi.is_finite())
        {
            return Expect::Any;
        }
        let cube = present(self.textures.cube, "cube");
        let corners = interval::corners(b);
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let mut any = false;
        for face in 0..6 {
            let (axis, positive) = (face / 2, face % 2 == 0);
            let reach = if positive { b[axis].hi } else { -b[axis].lo };
            let least = |k: usize| {
                if b[k].contains_zero() {
                    0.0
                } else {
                    b[k].lo.abs().min(b[k].hi.abs())
                }
            };
            if reach <= 0.0 || (0..3).filter(|&k| k != axis).any(|k| least(k) > reach) {
                continue;
            }
            let on_side = if positive {
                b[axis].lo > 0.0
            } else {
                b[axis].hi < 0.0
            };
            let (s_range, t_range) = if on_side {
                let st: Vec<[f64; 2]> = corners
                    .iter()
                    .map(|v| sample::face_coords(face, *v))
                    .collect();
                let r = |k: usize| {
                    let l = st.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
                    let h = st.iter().map(|c| c[k]).fold(f64::NEG_INFINITY, f64::max);
                    [l.max(0.0), h.min(1.0)]
                };
                (r(0), r(1))
            } else {
                ([0.0, 1.0], [0.0, 1.0])
            };
            let (c_lo, c_hi, corner) =
                sample::cube_range(cube, face, s_range, t_range, self.textures.filter);
            any |= corner;
            for k in 0..4 {
                lo[k] = lo[k].min(c_lo[k]);
                hi[k] = hi[k].max(c_hi[k]);
            }
        }
        if any || lo[0] == f64::INFINITY {
            Expect::Any
        } else {
            Expect::Range { lo, hi }
        }
    }

    /// The colour range of cube fetches at any of `directions`: every face one of them may
    /// select, and on each face the range of face coordinates they cover.
    fn cube_outcome(&self, directions: &[[f64; 3]]) -> Expect {
        let err = self.precision.coordinate_relative_error;
        let cube = present(self.textures.cube, "cube");
        let mut faces: Vec<usize> = Vec::new();
        for r in directions {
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
            for r in directions {
                let (sc, tc, ma) = sample::face_components(face, *r);
                let on_side = sample::major_sign_matches(face, *r) && ma > 0.0;
                for (range, c) in [(&mut s_range, sc), (&mut t_range, tc)] {
                    if on_side {
                        let v = 0.5 * c / ma + 0.5;
                        range[0] = range[0].min((v - err).max(0.0));
                        range[1] = range[1].max((v + err).min(1.0));
                    } else {
                        // Behind this face's plane: the set reaches the whole face.
                        *range = [0.0, 1.0];
                    }
                }
            }
            let (c_lo, c_hi, corner) =
                sample::cube_range(cube, face, s_range, t_range, self.textures.filter);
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
