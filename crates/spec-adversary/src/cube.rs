//! Cube sampling written from "Cube Map Face Selection", "Cube Map Edge Handling" and
//! "Wrapping Operation": a deterministic tie rule of this implementation's own, the face
//! coordinates in fp32, a seamless LINEAR footprint that walks onto the adjacent faces, a
//! corner texel by one of the methods the spec leaves open, and NEAREST clamped to the face.

use model::freedoms::FreedomId as Row;
use model::texture::{CubeMap, TexelFormat};
use model::{Filter, MipMode};

use crate::arith::Arith;
use crate::choice::{Chooser, Seed};
use crate::sample::{blended, level_weights, linear_axis, weight_bits};
use crate::texel::{converted, exact};

/// A deterministic rule for the face at a tie: the order in which the axes win. Taken once
/// per draw ("must be deterministic and depend only on (rx, ry, rz)").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TieRule {
    /// The axes from the one that wins a tie to the one that loses every tie.
    pub order: [usize; 3],
}

impl TieRule {
    /// The spec's recommendation: z over y over x.
    pub const RECOMMENDED: TieRule = TieRule { order: [2, 1, 0] };

    /// The rule a seed's implementation has.
    pub fn of(seed: Seed, rows: u64) -> Self {
        const ORDERS: [[usize; 3]; 6] = [
            [2, 1, 0],
            [0, 1, 2],
            [1, 2, 0],
            [0, 2, 1],
            [1, 0, 2],
            [2, 0, 1],
        ];
        TieRule {
            order: ORDERS[Chooser::per_draw(seed, rows, Row::CubeFace, 0, ORDERS.len())],
        }
    }

    /// The face of r: the largest |component|, ties by the rule.
    pub fn face(&self, r: [f32; 3]) -> usize {
        let m = r.map(f32::abs);
        let mut best = self.order[0];
        for &axis in &self.order[1..] {
            if m[axis] > m[best] {
                best = axis;
            }
        }
        2 * best + usize::from(r[best].is_sign_negative())
    }
}

/// (sc, tc, rc) of r on `face` by the table of "Cube Map Face Selection", rc the major
/// component itself (signed).
pub fn components(face: usize, r: [f32; 3]) -> (f32, f32, f32) {
    let [x, y, z] = r;
    match face {
        0 => (-z, -y, x),
        1 => (z, -y, x),
        2 => (x, z, y),
        3 => (x, -z, y),
        4 => (x, -y, z),
        _ => (-x, -y, z),
    }
}

/// The face coordinates s = ½ sc/|rc| + ½ (and t), in fp32, as a product by ½/|rc| or a
/// quotient by |rc| (an equivalent formula, "inherited").
pub fn face_coords(a: &mut Arith, face: usize, r: [f32; 3]) -> [f32; 2] {
    let (sc, tc, rc) = components(face, r);
    let m = rc.abs();
    if a.ch.pick(Row::Reassociation, 2) == 1 {
        let k = a.div(0.5, m);
        [a.mul_add(sc, k, 0.5), a.mul_add(tc, k, 0.5)]
    } else {
        let s = a.div(sc, m);
        let t = a.div(tc, m);
        [a.mul_add(s, 0.5, 0.5), a.mul_add(t, 0.5, 0.5)]
    }
}

/// Where the centre of texel (i, j) of `face`, off the face in one axis at most, lies: the
/// texel of the face the direction through it selects (the adjacent face across the shared
/// edge), or `None` off both axes (a corner).
fn walked(face: usize, i: i64, j: i64, n: u32) -> Option<(usize, u32, u32)> {
    let size = i64::from(n);
    let inside = |v: i64| (0..size).contains(&v);
    if inside(i) && inside(j) {
        return Some((face, i as u32, j as u32));
    }
    if !inside(i) && !inside(j) {
        return None;
    }
    // The centre's face coordinates in [-1, 1] (beyond the edge for the off axis), and the
    // direction through it on the face's plane: the inverse of the table above.
    let c = |v: i64| (2.0 * v as f64 + 1.0) / n as f64 - 1.0;
    let (sc, tc) = (c(i), c(j));
    let d = match face {
        0 => [1.0, -tc, -sc],
        1 => [-1.0, -tc, sc],
        2 => [sc, 1.0, tc],
        3 => [sc, -1.0, -tc],
        4 => [sc, -tc, 1.0],
        _ => [-sc, -tc, -1.0],
    };
    let m = d.map(f64::abs);
    let axis = (0..3).fold(0, |b, k| if m[k] > m[b] { k } else { b });
    let g = 2 * axis + usize::from(d[axis] < 0.0);
    let (gs, gt, gr) = components(g, d.map(|v| v as f32));
    let to = |v: f32| {
        let f = 0.5 * f64::from(v) / f64::from(gr.abs()) + 0.5;
        ((f * n as f64).floor() as i64).clamp(0, size - 1) as u32
    };
    Some((g, to(gs), to(gt)))
}

fn cube_texel(cube: &CubeMap, face: usize, x: u32, y: u32) -> [f64; 4] {
    exact(TexelFormat::Rgba8Unorm, &cube.faces[face], cube.size, x, y)
}

/// The corner texel of a footprint, by one of the methods "Cube Map Edge Handling" allows:
/// the three incident texels' average (recommended), one of them, or another value.
fn corner(ch: &mut Chooser, known: &[[f64; 4]]) -> [f64; 4] {
    match ch.pick(Row::CubeCorner, 5) {
        0 => std::array::from_fn(|c| known.iter().map(|t| t[c]).sum::<f64>() / known.len() as f64),
        1 => known[0],
        2 => known[known.len() - 1],
        3 => [0.0, 0.0, 0.0, 1.0],
        _ => [1.0; 4],
    }
}

/// One level's exact filtered colour at face coordinates `st` on `face`.
fn level_exact(
    a: &mut Arith,
    cube: &CubeMap,
    face: usize,
    st: [f32; 2],
    filter: Filter,
    bits: u32,
) -> [f64; 4] {
    let n = cube.size;
    match filter {
        Filter::Nearest => {
            let clamp = |v: f32| ((v.floor() as i64).clamp(0, i64::from(n) - 1)) as u32;
            let i = clamp(a.mul(st[0], n as f32));
            let j = clamp(a.mul(st[1], n as f32));
            cube_texel(cube, face, i, j)
        }
        Filter::Linear => {
            let bits = weight_bits(a, bits);
            let (i0, alpha) = linear_axis(a, st[0], n, bits);
            let (j0, beta) = linear_axis(a, st[1], n, bits);
            let taps =
                [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(di, dj)| walked(face, i0 + di, j0 + dj, n));
            let known: Vec<[f64; 4]> = taps
                .iter()
                .flatten()
                .map(|&(f, x, y)| cube_texel(cube, f, x, y))
                .collect();
            let t = taps.map(|tap| match tap {
                Some((f, x, y)) => cube_texel(cube, f, x, y),
                None => corner(a.ch, &known),
            });
            let w = [
                (1.0 - alpha) * (1.0 - beta),
                alpha * (1.0 - beta),
                (1.0 - alpha) * beta,
                alpha * beta,
            ];
            std::array::from_fn(|c| (0..4).map(|k| w[k] * t[k][c]).sum())
        }
    }
}

/// What a cube lookup did: the colour, the face and its coordinates.
#[derive(Clone, Copy, Debug)]
pub struct CubeFetch {
    /// The filtered colour.
    pub colour: [f32; 4],
    /// The face selected.
    pub face: usize,
    /// The face coordinates.
    pub st: [f32; 2],
}

/// A lookup of `chain` at direction r and image level d'.
#[allow(clippy::too_many_arguments)]
pub fn fetch_cube(
    a: &mut Arith,
    rule: TieRule,
    chain: &[CubeMap],
    filter: Filter,
    mode: MipMode,
    r: [f32; 3],
    d: f64,
    (sub_texel_bits, mipmap_bits): (u32, u32),
) -> CubeFetch {
    let face = rule.face(r);
    let st = face_coords(a, face, r);
    let weights = level_weights(a, mode, d, chain.len(), mipmap_bits);
    let mut exact = [0.0; 4];
    for (level, w) in weights {
        if w == 0.0 {
            continue;
        }
        let v = level_exact(a, &chain[level], face, st, filter, sub_texel_bits);
        for c in 0..4 {
            exact[c] += w * v[c];
        }
    }
    let colour = if filter == Filter::Linear || mode == MipMode::Linear {
        blended(a, exact, TexelFormat::Rgba8Unorm)
    } else {
        converted(a.ch, TexelFormat::Rgba8Unorm, exact)
    };
    CubeFetch { colour, face, st }
}
