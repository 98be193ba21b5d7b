//! The GPU set-up's vertex program (glsl/setup.vert) in interval arithmetic: from the f32
//! values the shader reads, every value a conformant implementation may output, operation by
//! operation with the bounds of `interval` (Vulkan "Precision and Operation of SPIR-V
//! Instructions"; docs/error-bounds.md, "The vertex stage"). With `EXACT` rounding the same
//! program gives the exact set-up of those inputs, the truth the `vertex` stage is measured
//! against.

use super::bounds::{component_ratio, StageStat};
use super::interval::{dot, dot_any, dot_self, Format, Iv, Iv3, FP32};
use crate::inputs::VERTEX_PROBE_VECS;
use crate::inputs::{ObjectVertex, SetupBlock, Vertex};
use crate::program::Technique;

/// The probe stage that judges the GPU set-up's outputs.
pub const VERTEX_STAGE: &str = "vertex";

/// No rounding: interval ends are computed in f64, so a point stays a point (to f64 rounding,
/// far below any fp32 bound).
pub const EXACT: Format = Format {
    ulp: 0.0,
    min_normal: 0.0,
    max: f64::INFINITY,
};

/// A vertex's outputs: clip position, then tc0..tc3 (the vertex probe's order).
pub type VertexOut = [[Iv; 4]; 5];

/// One vertex's outputs under rounding `f`.
pub fn vertex_program(
    block: &SetupBlock,
    v: &ObjectVertex,
    technique: Technique,
    patch: bool,
    f: Format,
) -> VertexOut {
    let surface = if patch {
        patch_surface(&block.control, v.position[0], v.position[1], f)
    } else {
        let p = |a: [f32; 4]| point3([a[0], a[1], a[2]]);
        Surface {
            p: p(v.position),
            t: p(v.tangent),
            b: p(v.binormal),
            n: p(v.normal),
        }
    };
    let [px, py, pz] = surface.p;
    let eye: [Iv; 4] = mat_vec(&matrix(&block.modelview), &[px, py, pz, Iv::point(1.0)], f);
    let clip: [Iv; 4] = mat_vec(&matrix(&block.projection), &eye, f);
    let at = Eyed {
        normal_matrix: matrix(&block.normal_matrix),
        to_cube: matrix(&block.to_cube),
        eye: [eye[0], eye[1], eye[2]],
        n_eye: mat_vec(&matrix(&block.normal_matrix), &surface.n, f),
        half: Iv::point(f64::from(block.env[0])),
        surface,
        f,
    };
    let zero = [Iv::point(0.0); 4];
    let mut out = [clip, point4(v.st), zero, zero, zero];
    match technique {
        Technique::Reflect => out[2..].copy_from_slice(&at.texel_matrix_rows()),
        Technique::PerVertex => out[1] = at.reflection(),
        Technique::Offset | Technique::OffsetScale => out[2] = at.sphere_map(),
        Technique::DotTexture2d => out[2..4].copy_from_slice(&at.dot_texture_rows()),
    }
    out
}

/// A vertex carried into eye space, with what each technique's set-up reads.
struct Eyed {
    surface: Surface,
    normal_matrix: [Iv3; 3],
    to_cube: [Iv3; 3],
    eye: Iv3,
    n_eye: Iv3,
    /// 0.5 env_scale.
    half: Iv,
    f: Format,
}

impl Eyed {
    /// tc1..tc3: the rows of T = C M^-T [T B N] and e = -C p_eye.
    fn texel_matrix_rows(&self) -> [[Iv; 4]; 3] {
        let (s, f) = (&self.surface, self.f);
        let e: Iv3 = mat_vec(&self.to_cube, &self.eye, f).map(negate);
        let cn = mat_mul(&self.to_cube, &self.normal_matrix, f);
        let tt: Iv3 = mat_vec(&cn, &s.t, f);
        let bb: Iv3 = mat_vec(&cn, &s.b, f);
        let nn: Iv3 = mat_vec(&cn, &s.n, f);
        std::array::from_fn(|i| [tt[i], bb[i], nn[i], e[i]])
    }

    /// tc0: r = C (u - 2 n (n.u)), q = 1.
    fn reflection(&self) -> [Iv; 4] {
        let f = self.f;
        let uu = normalize(self.eye, f);
        let nn = normalize(self.n_eye, f);
        let d = dot(nn, uu, f);
        let reflected: Iv3 = std::array::from_fn(|k| {
            let two_n = Iv::point(2.0).mul(nn[k], f);
            uu[k].sub(two_n.mul(d, f), f)
        });
        let [x, y, z] = mat_vec(&self.to_cube, &reflected, f);
        [x, y, z, Iv::point(1.0)]
    }

    /// tc1: the sphere-map coordinates of the normal.
    fn sphere_map(&self) -> [Iv; 4] {
        let nn = normalize(self.n_eye, self.f);
        let coordinate = |c: Iv| sphere(self.half, c, self.f);
        [
            coordinate(nn[0]),
            coordinate(nn[1]),
            Iv::point(0.0),
            Iv::point(1.0),
        ]
    }

    /// tc1, tc2: the per-vertex 2x2 matrix (eye-space tangent and binormal scaled like the
    /// normal's xy) beside the sphere-map coordinates.
    fn dot_texture_rows(&self) -> [[Iv; 4]; 2] {
        let (s, f) = (&self.surface, self.f);
        let len = dot_self(self.n_eye, f).sqrt_clamped(f);
        let nn = self.n_eye.map(|c| c.div(len, f));
        let k = self.half.div(len, f);
        let tt: Iv3 = mat_vec(&self.normal_matrix, &s.t, f).map(|c| c.mul(k, f));
        let bb: Iv3 = mat_vec(&self.normal_matrix, &s.b, f).map(|c| c.mul(k, f));
        let w = Iv::point(0.0);
        std::array::from_fn(|i| [tt[i], bb[i], sphere(self.half, nn[i], f), w])
    }
}

/// The fp32 bound and the exact value of one vertex's outputs.
pub fn vertex_bound_and_truth(
    block: &SetupBlock,
    v: &ObjectVertex,
    technique: Technique,
    patch: bool,
) -> (VertexOut, [[f64; 4]; 5]) {
    let bound = vertex_program(block, v, technique, patch, FP32);
    (bound, exact_outputs(block, v, technique, patch))
}

/// The exact set-up of the f32 inputs: the program without rounding, whose intervals are
/// points up to f64 rounding.
fn exact_outputs(
    block: &SetupBlock,
    v: &ObjectVertex,
    technique: Technique,
    patch: bool,
) -> [[f64; 4]; 5] {
    vertex_program(block, v, technique, patch, EXACT).map(|c| c.map(|x| 0.5 * (x.lo + x.hi)))
}

/// The model's stand-in for the shader's outputs where they are not read back: the exact
/// set-up of the f32 inputs, rounded once to f32 (inside every conformant bound).
pub fn rounded_outputs(
    block: &SetupBlock,
    vertices: &[ObjectVertex],
    technique: Technique,
    patch: bool,
) -> Vec<Vertex> {
    let round = |c: [f64; 4]| c.map(|x| x as f32);
    vertices
        .iter()
        .map(|v| {
            let [clip, tc0, tc1, tc2, tc3] = exact_outputs(block, v, technique, patch);
            Vertex {
                clip: round(clip),
                tc: [round(tc0), round(tc1), round(tc2), round(tc3)],
            }
        })
        .collect()
}

/// One vertex's outputs as the shader wrote them against their bound.
#[derive(Clone, Copy, Debug)]
pub struct VertexMeasure {
    /// The index of the vertex in the vertex buffer.
    pub index: u32,
    /// The pixel the vertex projects to.
    pub pixel: (u32, u32),
    /// Largest |GPU - truth| over its 20 outputs.
    pub observed: f64,
    /// Largest observed / allowed; > 1 is out of bounds.
    pub ratio: f64,
    /// Outputs whose bound is infinite.
    pub unbounded: usize,
    /// An output is NaN or infinite (the other figures are then 0).
    pub non_finite: bool,
}

/// Every vertex's measure, from the vertex probe `gpu`, in a `width` x `height` image.
pub fn vertex_measures(
    block: &SetupBlock,
    vertices: &[ObjectVertex],
    technique: Technique,
    patch: bool,
    gpu: &[[[f32; 4]; VERTEX_PROBE_VECS]],
    (width, height): (u32, u32),
) -> Vec<VertexMeasure> {
    vertices
        .iter()
        .zip(gpu)
        .enumerate()
        .map(|(index, (v, g))| {
            let (bound, truth) = vertex_bound_and_truth(block, v, technique, patch);
            let mut m = VertexMeasure {
                index: index as u32,
                pixel: window_pixel(truth[0], width, height),
                observed: 0.0,
                ratio: 0.0,
                unbounded: 0,
                non_finite: g.iter().flatten().any(|x| !x.is_finite()),
            };
            if m.non_finite {
                return m;
            }
            for (k, c) in (0..VERTEX_PROBE_VECS).flat_map(|k| (0..4).map(move |c| (k, c))) {
                let (gv, tv, b) = (f64::from(g[k][c]), truth[k][c], bound[k][c]);
                m.observed = m.observed.max((gv - tv).abs());
                m.unbounded += usize::from(!b.lo.is_finite() || !b.hi.is_finite());
                m.ratio = m.ratio.max(component_ratio(gv, tv, b));
            }
            m
        })
        .collect()
}

/// The `vertex` stage over every vertex's measure: the worst vertex is named and placed at its
/// pixel.
pub fn vertex_stage(measures: &[VertexMeasure]) -> StageStat {
    let mut stat = StageStat {
        stage: VERTEX_STAGE.to_string(),
        ..Default::default()
    };
    for m in measures {
        if m.non_finite {
            stat.non_finite += 1;
            continue;
        }
        stat.checked += 1;
        stat.unbounded += m.unbounded;
        stat.max_observed = stat.max_observed.max(m.observed);
        if m.ratio > stat.max_ratio || stat.worst_vertex.is_none() {
            stat.max_ratio = stat.max_ratio.max(m.ratio);
            stat.worst_vertex = Some(m.index);
            stat.worst_pixel = Some(m.pixel);
        }
    }
    stat
}

/// The measures as CSV, one vertex a line: what `render --probes` and a failing case's
/// artefacts write as `vertex.csv`.
pub fn vertex_csv(measures: &[VertexMeasure]) -> String {
    let mut csv = String::from("vertex,x,y,max_observed,observed_over_allowed,non_finite\n");
    for m in measures {
        csv += &format!(
            "{},{},{},{:e},{:.6},{}\n",
            m.index, m.pixel.0, m.pixel.1, m.observed, m.ratio, m.non_finite
        );
    }
    csv
}

/// The pixel a clip-space position lands on (Vulkan "Coordinate Transformations", a
/// full-image viewport), clamped into the image.
fn window_pixel(clip: [f64; 4], width: u32, height: u32) -> (u32, u32) {
    let to = |ndc: f64, size: u32| {
        let x = (ndc * 0.5 + 0.5) * f64::from(size);
        x.clamp(0.0, f64::from(size - 1)) as u32
    };
    (to(clip[0] / clip[3], width), to(clip[1] / clip[3], height))
}

struct Surface {
    p: Iv3,
    t: Iv3,
    b: Iv3,
    n: Iv3,
}

fn point3(a: [f32; 3]) -> Iv3 {
    a.map(|x| Iv::point(f64::from(x)))
}

fn point4(a: [f32; 4]) -> [Iv; 4] {
    a.map(|x| Iv::point(f64::from(x)))
}

fn negate(x: Iv) -> Iv {
    Iv {
        lo: -x.hi,
        hi: -x.lo,
    }
}

/// A column-major f32 matrix with R rows as point intervals (the vec4 columns' first R).
fn matrix<const R: usize, const C: usize>(cols: &[[f32; 4]; C]) -> [[Iv; R]; C] {
    cols.map(|c| std::array::from_fn(|r| Iv::point(f64::from(c[r]))))
}

/// OpMatrixTimesVector: each row a dot product in any summation order.
fn mat_vec<const R: usize, const C: usize>(m: &[[Iv; R]; C], v: &[Iv; C], f: Format) -> [Iv; R] {
    std::array::from_fn(|r| {
        let row: [Iv; C] = std::array::from_fn(|c| m[c][r]);
        dot_any(&row, v, f)
    })
}

/// OpMatrixTimesMatrix of 3x3 matrices: each entry a dot product.
fn mat_mul(a: &[Iv3; 3], b: &[Iv3; 3], f: Format) -> [Iv3; 3] {
    b.map(|column| mat_vec(a, &column, f))
}

/// GLSL normalize, inherited from x * inversesqrt(dot(x, x)).
fn normalize(v: Iv3, f: Format) -> Iv3 {
    let k = dot_self(v, f).inverse_sqrt(f);
    v.map(|c| c.mul(k, f))
}

fn cross(a: Iv3, b: Iv3, f: Format) -> Iv3 {
    let term = |i: usize, j: usize| a[i].mul(b[j], f).sub(a[j].mul(b[i], f), f);
    [term(1, 2), term(2, 0), term(0, 1)]
}

/// A sphere-map coordinate, 0.5 + half n.
fn sphere(half: Iv, n: Iv, f: Format) -> Iv {
    Iv::point(0.5).add(half.mul(n, f), f)
}

/// The cubic Bernstein basis at x, as glsl/setup.vert evaluates it left to right.
fn bernstein(x: Iv, f: Format) -> [Iv; 4] {
    let s = Iv::point(1.0).sub(x, f);
    let three = Iv::point(3.0);
    [
        s.mul(s, f).mul(s, f),
        three.mul(x, f).mul(s, f).mul(s, f),
        three.mul(x, f).mul(x, f).mul(s, f),
        x.mul(x, f).mul(x, f),
    ]
}

/// d/dx of the basis, with its factor 3.
fn d_bernstein(x: Iv, f: Format) -> [Iv; 4] {
    let s = Iv::point(1.0).sub(x, f);
    let (three, six) = (Iv::point(3.0), Iv::point(6.0));
    let neg_three = Iv::point(-3.0);
    [
        neg_three.mul(s, f).mul(s, f),
        three.mul(s, f).mul(s, f).sub(six.mul(x, f).mul(s, f), f),
        six.mul(x, f).mul(s, f).sub(three.mul(x, f).mul(x, f), f),
        three.mul(x, f).mul(x, f),
    ]
}

/// The patch's point and normalised frame at (u, v): each coordinate of p, dp/du and dp/dv a
/// sum of 16 weighted control points in any order.
fn patch_surface(control: &[[f32; 4]; 16], u: f32, v: f32, f: Format) -> Surface {
    let (u, v) = (Iv::point(f64::from(u)), Iv::point(f64::from(v)));
    let (bu, bv, du, dv) = (
        bernstein(u, f),
        bernstein(v, f),
        d_bernstein(u, f),
        d_bernstein(v, f),
    );
    let weights = |a: &[Iv; 4], b: &[Iv; 4]| -> [Iv; 16] {
        std::array::from_fn(|k| a[k / 4].mul(b[k % 4], f))
    };
    let sum = |w: [Iv; 16]| -> Iv3 {
        std::array::from_fn(|axis| {
            let c: [Iv; 16] = std::array::from_fn(|k| Iv::point(f64::from(control[k][axis])));
            dot_any(&w, &c, f)
        })
    };
    let p = sum(weights(&bu, &bv));
    let pu = sum(weights(&du, &bv));
    let pv = sum(weights(&bu, &dv));
    let t = normalize(pu, f);
    let n = normalize(cross(pu, pv, f), f);
    Surface {
        p,
        t,
        b: cross(n, t, f),
        n,
    }
}
