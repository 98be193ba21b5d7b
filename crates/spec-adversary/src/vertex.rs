//! The GPU set-up's vertex program (glsl/setup.vert) in this implementation's fp32
//! arithmetic: matrix products with their sums in any order, normalize as x * inversesqrt,
//! length as sqrt(dot), each operation within its row's bound (`freedoms`' VertexArithmetic:
//! the SPIR-V rows, operation by operation).

use model::freedoms::FreedomId as Row;
use model::program::Technique;
use model::{ObjectVertex, SetupBlock, Vertex};

use crate::arith::Arith;
use crate::choice::{Chooser, Seed};

type V3 = [f32; 3];

fn xyz(v: [f32; 4]) -> V3 {
    [v[0], v[1], v[2]]
}

/// mat * v for a column-major matrix of `C` columns of 4 (mat4, or std140's mat3 as vec4s).
fn mat_vec<const C: usize, const R: usize>(
    a: &mut Arith,
    m: &[[f32; 4]; C],
    v: [f32; C],
) -> [f32; R] {
    std::array::from_fn(|r| {
        let row: [f32; C] = std::array::from_fn(|c| m[c][r]);
        dot_n(a, &row, &v)
    })
}

/// A dot product of n terms, summed in either direction.
fn dot_n(a: &mut Arith, x: &[f32], y: &[f32]) -> f32 {
    let mut order: Vec<usize> = (0..x.len()).collect();
    if a.ch.pick(Row::Reassociation, 2) == 1 {
        order.reverse();
    }
    let mut sum = a.mul(x[order[0]], y[order[0]]);
    for &k in &order[1..] {
        sum = a.mul_add(x[k], y[k], sum);
    }
    sum
}

fn normalize(a: &mut Arith, v: V3) -> V3 {
    let nn = a.dot_self(v);
    let k = a.inverse_sqrt(nn);
    v.map(|c| a.mul(c, k))
}

fn cross(a: &mut Arith, x: V3, y: V3) -> V3 {
    let c = |a: &mut Arith, i: usize, j: usize| {
        let p = a.mul(x[j], y[i]);
        a.mul_sub(x[i], y[j], p)
    };
    [c(a, 1, 2), c(a, 2, 0), c(a, 0, 1)]
}

fn bernstein(a: &mut Arith, x: f32) -> [f32; 4] {
    let s = a.sub(1.0, x);
    let ss = a.mul(s, s);
    let xx = a.mul(x, x);
    let three_x = a.mul(3.0, x);
    let three_xx = a.mul(3.0, xx);
    [
        a.mul(ss, s),
        a.mul(three_x, ss),
        a.mul(three_xx, s),
        a.mul(xx, x),
    ]
}

fn d_bernstein(a: &mut Arith, x: f32) -> [f32; 4] {
    let s = a.sub(1.0, x);
    let ss = a.mul(s, s);
    let xs = a.mul(x, s);
    let xx = a.mul(x, x);
    let m3ss = a.mul(-3.0, ss);
    let three_ss = a.mul(3.0, ss);
    let six_xs = a.mul(6.0, xs);
    let three_xx = a.mul(3.0, xx);
    [
        m3ss,
        a.sub(three_ss, six_xs),
        a.sub(six_xs, three_xx),
        three_xx,
    ]
}

/// The patch at (u, v): p, T = normalize(dp/du), N = normalize(dp/du x dp/dv), B = N x T.
fn patch(a: &mut Arith, control: &[[f32; 4]; 16], uv: [f32; 2]) -> [V3; 4] {
    let (bu, bv) = (bernstein(a, uv[0]), bernstein(a, uv[1]));
    let (du, dv) = (d_bernstein(a, uv[0]), d_bernstein(a, uv[1]));
    let (mut p, mut pu, mut pv) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 3]);
    for i in 0..4 {
        for j in 0..4 {
            let c = xyz(control[4 * i + j]);
            let w = [
                a.mul(bu[i], bv[j]),
                a.mul(du[i], bv[j]),
                a.mul(bu[i], dv[j]),
            ];
            for k in 0..3 {
                p[k] = a.mul_add(w[0], c[k], p[k]);
                pu[k] = a.mul_add(w[1], c[k], pu[k]);
                pv[k] = a.mul_add(w[2], c[k], pv[k]);
            }
        }
    }
    let t = normalize(a, pu);
    let n_raw = cross(a, pu, pv);
    let n = normalize(a, n_raw);
    let b = cross(a, n, t);
    [p, t, b, n]
}

/// One vertex's outputs: clip position, then tc0..tc3 (the vertex probe's order).
pub fn vertex(
    a: &mut Arith,
    block: &SetupBlock,
    v: &ObjectVertex,
    technique: Technique,
    patch_surface: bool,
) -> [[f32; 4]; 5] {
    let [p, t, b, n] = if patch_surface {
        patch(a, &block.control, [v.position[0], v.position[1]])
    } else {
        [
            xyz(v.position),
            xyz(v.tangent),
            xyz(v.binormal),
            xyz(v.normal),
        ]
    };
    let eye: [f32; 4] = mat_vec(a, &block.modelview, [p[0], p[1], p[2], 1.0]);
    let clip: [f32; 4] = mat_vec(a, &block.projection, eye);
    let n_eye: V3 = mat_vec(a, &block.normal_matrix, n);
    let half = block.env[0];
    let zero = [0.0; 4];
    let mut out = [clip, v.st, zero, zero, zero];
    match technique {
        Technique::Reflect => {
            let ce: V3 = mat_vec(a, &block.to_cube, xyz(eye));
            let e = ce.map(|c| -c);
            // cn = to_cube * normal_matrix, column by column.
            let cn: [[f32; 4]; 3] = std::array::from_fn(|c| {
                let col: V3 = mat_vec(a, &block.to_cube, xyz(block.normal_matrix[c]));
                [col[0], col[1], col[2], 0.0]
            });
            let tt: V3 = mat_vec(a, &cn, t);
            let bb: V3 = mat_vec(a, &cn, b);
            let nn: V3 = mat_vec(a, &cn, n);
            for i in 0..3 {
                out[2 + i] = [tt[i], bb[i], nn[i], e[i]];
            }
        }
        Technique::PerVertex => {
            let uu = normalize(a, xyz(eye));
            let nn = normalize(a, n_eye);
            let d = a.dot3(nn, uu);
            let twice = a.mul(2.0, d);
            let r: V3 = std::array::from_fn(|k| a.sub_mul(uu[k], twice, nn[k]));
            let rc: V3 = mat_vec(a, &block.to_cube, r);
            out[1] = [rc[0], rc[1], rc[2], 1.0];
        }
        Technique::Offset | Technique::OffsetScale => {
            let nn = normalize(a, n_eye);
            out[2] = [
                a.mul_add(half, nn[0], 0.5),
                a.mul_add(half, nn[1], 0.5),
                0.0,
                1.0,
            ];
        }
        Technique::DotTexture2d => {
            let len_sq = a.dot_self(n_eye);
            let len = a.sqrt(len_sq);
            let nn = n_eye.map(|c| a.div(c, len));
            let k = a.div(half, len);
            let te: V3 = mat_vec(a, &block.normal_matrix, t);
            let be: V3 = mat_vec(a, &block.normal_matrix, b);
            let (tt, bb) = (te.map(|c| a.mul(c, k)), be.map(|c| a.mul(c, k)));
            out[2] = [tt[0], bb[0], a.mul_add(half, nn[0], 0.5), 0.0];
            out[3] = [tt[1], bb[1], a.mul_add(half, nn[1], 0.5), 0.0];
        }
    }
    out
}

/// Every vertex through the set-up: the vertices the fragment stages read, and the vertex
/// probe (the same values). `rows` gates the stage as a whole through its VertexArithmetic
/// bit: on, every arithmetic row takes its choices here; off, every operation is nominal.
pub fn set_up(
    (seed, rows): (Seed, u64),
    block: &SetupBlock,
    vertices: &[ObjectVertex],
    (technique, patch_surface): (Technique, bool),
) -> (Vec<Vertex>, Vec<[[f32; 4]; 5]>, crate::Hits) {
    let mut hits = crate::Hits::default();
    let probe: Vec<[[f32; 4]; 5]> = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            // The VertexArithmetic row stands for every arithmetic row in the vertex stage:
            // on, they take their choices there; off, the stage is nominal.
            let mut ch = Chooser::new(seed, 0xbe7e ^ ((i as u64) << 16));
            if rows & (1 << Row::VertexArithmetic as u64) == 0 {
                ch = ch.nominal();
            }
            let out = vertex(
                &mut Arith { ch: &mut ch },
                block,
                v,
                technique,
                patch_surface,
            );
            hits.0[Row::VertexArithmetic as usize] += 1;
            hits.add(&ch.hits);
            out
        })
        .collect();
    let fragment_inputs = probe
        .iter()
        .map(|o| Vertex {
            clip: o[0],
            tc: [o[1], o[2], o[3], o[4]],
        })
        .collect();
    (fragment_inputs, probe, hits)
}
