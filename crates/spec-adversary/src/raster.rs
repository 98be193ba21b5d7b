//! Rasterization written from "Rasterization", "Basic Polygon Rasterization" and "Vertex
//! Post-Processing": the viewport transform in fp32, positions snapped to
//! subPixelPrecisionBits by a rule of this implementation's own, coverage at the pixel centre
//! with a shared-edge rule of its own, back faces culled, and the attributes interpolated
//! perspective-correctly in fp32 from the snapped or the unsnapped positions.

use model::freedoms::FreedomId as Row;
use model::Vertex;

use crate::arith::Arith;
use crate::choice::{Chooser, Seed};

/// How this implementation snaps and breaks edge ties, fixed for a draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RasterRule {
    /// Snap to the nearest sub-pixel location, else truncate towards -inf.
    pub round: bool,
    /// Which edges own their samples: 0 top-left, 1 bottom-right, 2 top-right, 3 bottom-left.
    /// Each gives a shared edge's samples to exactly one of its two triangles.
    pub ties: usize,
    /// Set the attribute planes up from the snapped positions, else the unsnapped ones.
    pub snapped_planes: bool,
}

impl RasterRule {
    /// The rule of a seed's implementation.
    pub fn of(seed: Seed, rows: u64) -> Self {
        Self {
            round: Chooser::per_draw(seed, rows, Row::Snapping, 0, 2) == 0,
            ties: Chooser::per_draw(seed, rows, Row::Snapping, 1, 4),
            snapped_planes: Chooser::per_draw(seed, rows, Row::Interpolation, 0, 2) == 0,
        }
    }

    /// Whether a sample exactly on the edge from -> to (interior to its left in y-down
    /// coordinates, positive area) belongs to the triangle.
    fn owns(&self, from: [f64; 2], to: [f64; 2]) -> bool {
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        let top_left = dy < 0.0 || (dy == 0.0 && dx > 0.0);
        let top_right = dy < 0.0 || (dy == 0.0 && dx < 0.0);
        match self.ties {
            0 => top_left,
            1 => !top_left,
            2 => top_right,
            _ => !top_right,
        }
    }
}

/// A triangle after set-up: snapped positions (for coverage), the positions its planes use,
/// depths and clip w, in the canonical orientation (positive edge functions inside).
#[derive(Clone, Debug)]
pub struct Triangle {
    /// The vertex indices, reordered to the canonical orientation.
    pub v: [usize; 3],
    /// The snapped window positions, exact multiples of 2^-subPixelPrecisionBits.
    pub snapped: [[f64; 2]; 3],
    /// The positions the attribute planes are set up from.
    pub planes: [[f32; 2]; 3],
    /// Window-space depth.
    pub z: [f32; 3],
    /// Clip w.
    pub w: [f32; 3],
}

fn edge(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// The window position of a vertex in fp32 (x_f = (p_x/2) x_d + o_x) and its depth.
fn window(a: &mut Arith, clip: [f32; 4], size: (u32, u32)) -> ([f32; 2], f32) {
    let [x, y, z, w] = clip;
    let (hx, hy) = (size.0 as f32 * 0.5, size.1 as f32 * 0.5);
    let xd = a.div(x, w);
    let yd = a.div(y, w);
    let zd = a.div(z, w);
    ([a.mul_add(xd, hx, hx), a.mul_add(yd, hy, hy)], zd)
}

/// The triangles of a mesh that survive set-up: every vertex in front (clipping is not
/// modelled), not degenerate, not back-facing where culled.
pub fn set_up(
    (seed, rows): (Seed, u64),
    rule: RasterRule,
    vertices: &[Vertex],
    indices: &[u32],
    size: (u32, u32),
    (bits, cull_back): (u32, bool),
) -> Vec<Triangle> {
    let scale = f64::from(1u32 << bits);
    let snap = |v: f32| {
        let s = f64::from(v) * scale;
        (if rule.round { s.round() } else { s.floor() }) / scale
    };
    let placed: Vec<([f32; 2], f32)> = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut ch = Chooser::new(seed, 0xface ^ ((i as u64) << 8)).with_rows(rows);
            window(&mut Arith { ch: &mut ch }, v.clip, size)
        })
        .collect();
    let mut out = Vec::new();
    for t in indices.chunks_exact(3) {
        let mut v = [t[0] as usize, t[1] as usize, t[2] as usize];
        if v.iter().any(|&i| vertices[i].clip[3] <= 0.0) {
            continue;
        }
        let s = v.map(|i| placed[i].0.map(snap));
        // Vulkan's a = -1/2 sum(x_i y_(i+1) - x_(i+1) y_i); a > 0 front-facing with CCW.
        let area = -0.5
            * (0..3)
                .map(|i| s[i][0] * s[(i + 1) % 3][1] - s[(i + 1) % 3][0] * s[i][1])
                .sum::<f64>();
        if area == 0.0 || (cull_back && area < 0.0) {
            continue;
        }
        if edge(s[0], s[1], s[2]) < 0.0 {
            v.swap(1, 2);
        }
        let snapped = v.map(|i| placed[i].0.map(snap));
        let planes = v.map(|i| {
            if rule.snapped_planes {
                placed[i].0.map(|c| snap(c) as f32)
            } else {
                placed[i].0
            }
        });
        out.push(Triangle {
            v,
            snapped,
            planes,
            z: v.map(|i| placed[i].1),
            w: v.map(|i| vertices[i].clip[3]),
        });
    }
    out
}

impl Triangle {
    /// Whether the centre of pixel (x, y) is covered, by the snapped edges and the tie rule.
    pub fn covers(&self, rule: RasterRule, x: u32, y: u32) -> bool {
        let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
        let [a, b, c] = self.snapped;
        [(b, c), (c, a), (a, b)].iter().all(|&(from, to)| {
            let e = edge(from, to, p);
            e > 0.0 || (e == 0.0 && rule.owns(from, to))
        })
    }

    /// The pixels whose centres the triangle may cover: its snapped bounding box, clipped.
    pub fn pixel_box(&self, size: (u32, u32)) -> Option<([u32; 2], [u32; 2])> {
        let lo = |k: usize| {
            self.snapped
                .iter()
                .map(|p| p[k])
                .fold(f64::INFINITY, f64::min)
        };
        let hi = |k: usize| {
            self.snapped
                .iter()
                .map(|p| p[k])
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let first = |v: f64| (v - 0.5).ceil().max(0.0);
        let last = |v: f64, n: u32| ((v - 0.5).floor()).min(f64::from(n) - 1.0);
        let (x0, x1) = (first(lo(0)), last(hi(0), size.0));
        let (y0, y1) = (first(lo(1)), last(hi(1), size.1));
        (x0 <= x1 && y0 <= y1).then_some(([x0 as u32, y0 as u32], [x1 as u32, y1 as u32]))
    }

    /// The perspective-correct barycentric weights at the centre of (x, y), in fp32, and the
    /// depth (linear in the screen); inside the triangle or not (a helper's extrapolation).
    pub fn weights(&self, a: &mut Arith, x: u32, y: u32) -> ([f32; 3], f32) {
        let p = [x as f32 + 0.5, y as f32 + 0.5];
        let [q0, q1, q2] = self.planes;
        let mut e = |s: [f32; 2], t: [f32; 2], p: [f32; 2]| {
            let (dx, dy) = (a.sub(t[0], s[0]), a.sub(t[1], s[1]));
            let (px, py) = (a.sub(p[0], s[0]), a.sub(p[1], s[1]));
            let right = a.mul(dy, px);
            a.mul_sub(dx, py, right)
        };
        let ea = e(q1, q2, p);
        let eb = e(q2, q0, p);
        let ec = e(q0, q1, p);
        let area = e(q0, q1, q2);
        let lin = [ea, eb, ec].map(|v| a.div(v, area));
        let depth = a.dot3(lin, self.z);
        let persp = [0, 1, 2].map(|i| a.div(lin[i], self.w[i]));
        let first = a.add(persp[0], persp[1]);
        let sum = a.add(first, persp[2]);
        ([0, 1, 2].map(|i| a.div(persp[i], sum)), depth)
    }
}

/// The four texture-coordinate sets at weights `w`: each component the weighted sum of the
/// vertices' values in fp32.
pub fn interpolate(
    a: &mut Arith,
    vertices: &[Vertex],
    tri: &Triangle,
    w: [f32; 3],
) -> [[f32; 4]; 4] {
    std::array::from_fn(|set| {
        std::array::from_fn(|c| {
            let values = tri.v.map(|i| vertices[i].tc[set][c]);
            a.dot3(w, values)
        })
    })
}
