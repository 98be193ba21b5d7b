//! The reference image's fast path: the scene's program in f32, as the GLSL runs it, for the
//! pixels the rasteriser keeps. A row is cut into spans of one triangle; each span's attributes
//! come from the triangle's plane along the row (`Plane`), and the covered pixels gather into
//! blocks of `BLOCK` that `scalar::Program` shades a stage at a time. Rows run in
//! parallel (rayon), and the row function is compiled for AVX2 and SSE4.1 beside the baseline,
//! picked at run time (multiversion): floor() becomes an instruction rather than a libm call,
//! and the f64 attribute arithmetic runs on 4-wide registers.
//!
//! A kernel with every stage a loop across the block's lanes (struct of arrays) was measured
//! and dropped: LLVM kept its loops scalar, and it ran at the per-fragment kernel's rate. What
//! is left is spent evenly on attributes and the two fetches (docs/bench.md, "The CPU model's
//! rate"). It agrees with `shade::<f32>` to one 8-bit step on few pixels (tests/fast_path.rs).

mod scalar;

use multiversion::multiversion;
use rayon::prelude::*;

use super::raster::{ScreenTriangle, NONE};
use super::ModelFrame;
use crate::scene::Vertex;

/// Pixels shaded together, a stage at a time.
const BLOCK: usize = 64;

/// A block of covered pixels of one row: their coordinate sets, as the fragment shader
/// receives them (f32), and their columns.
struct Lanes {
    tc: [scalar::Coords; BLOCK],
    xs: [u32; BLOCK],
    len: usize,
}

/// `to_unorm8`'s rounding: in f64, v * 255 + 0.5 is exact for an f32 v, so truncating it rounds
/// half up as `round` does (NaN gives 0 in both).
#[inline(always)]
fn unorm8(v: f32) -> u8 {
    (f64::from(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

impl Lanes {
    /// Appends pixels x0 .. x0 + k of row y, all of triangle `tri`, their attributes from the
    /// row's `Plane` in f64, rounded to f32 as the shader receives them. Against
    /// `raster::interpolate` of the barycentrics this moves an attribute by a few f64 ULPs of
    /// the row's largest term, far below the f32 rounding after it, and measured 10-15 % faster
    /// (one division a pixel instead of six).
    #[inline(always)]
    fn push_span(
        &mut self,
        tri: &ScreenTriangle,
        corners: &[[f64; 16]; 3],
        y: u32,
        x0: u32,
        k: usize,
    ) {
        let start = self.len;
        let py = f64::from(y) + 0.5;
        let plane = Plane::of(tri, corners, py);
        let lanes = self.tc[start..start + k]
            .iter_mut()
            .zip(&mut self.xs[start..start + k]);
        for ((tc, x), px) in lanes.zip(x0..) {
            let p = f64::from(px) + 0.5;
            let r = 1.0 / (plane.d[0] + p * plane.d[1]);
            for (i, v) in tc.as_flattened_mut().iter_mut().enumerate() {
                *v = ((plane.n[0][i] + p * plane.n[1][i]) * r) as f32;
            }
            *x = px;
        }
        self.len += k;
    }

    /// Shades the waiting pixels into `row` and empties the block.
    #[inline(always)]
    fn flush(&mut self, program: &scalar::Program, row: &mut [u8]) {
        let n = self.len;
        let mut colours = [[0.0f32; 4]; BLOCK];
        program.shade_block(&self.tc[..n], &mut colours[..n]);
        for (&x, c) in self.xs[..n].iter().zip(&colours) {
            let x = x as usize;
            row[4 * x..4 * x + 4].copy_from_slice(&c.map(unorm8));
        }
        self.len = 0;
    }
}

/// A triangle's perspective-correct attributes along one row, as linear functions of the
/// pixel centre's x: attribute c = (n0[c] + x n1[c]) / (d0 + x d1). Each edge function is linear
/// in x; weighted by 1/w and 1/area they give the numerators and the common denominator.
struct Plane {
    n: [[f64; 16]; 2],
    d: [f64; 2],
}

impl Plane {
    fn of(tri: &ScreenTriangle, corners: &[[f64; 16]; 3], py: f64) -> Self {
        let [a, b, c] = tri.p;
        // edge(u, v, p) = (v0 - u0)(py - u1) - (v1 - u1)(px - u0) = e0 + px e1.
        let edge = |u: [f64; 2], v: [f64; 2]| {
            [
                (v[0] - u[0]) * (py - u[1]) + (v[1] - u[1]) * u[0],
                -(v[1] - u[1]),
            ]
        };
        let e = [edge(b, c), edge(c, a), edge(a, b)];
        let w = tri.inv_w.map(|v| v / tri.area2);
        let mut plane = Plane {
            n: [[0.0; 16]; 2],
            d: [0.0; 2],
        };
        for ((e, w), corner) in e.iter().zip(w).zip(corners) {
            for ((d, n), e) in plane.d.iter_mut().zip(&mut plane.n).zip(e) {
                let weight = e * w;
                *d += weight;
                for (n, v) in n.iter_mut().zip(corner) {
                    *n += weight * v;
                }
            }
        }
        plane
    }
}

/// The three vertices' coordinate sets of a triangle, in f64 as `interpolate` reads them.
fn corners(vertices: &[Vertex], tri: &ScreenTriangle) -> [[f64; 16]; 3] {
    tri.vertices.map(|v| {
        let mut out = [0.0; 16];
        for (o, t) in out.iter_mut().zip(vertices[v].tc.as_flattened()) {
            *o = f64::from(*t);
        }
        out
    })
}

/// Row `y` of the reference image into `row` (RGBA8): the clear colour where no fragment is
/// kept.
#[multiversion(targets("x86_64+avx2+fma", "x86_64+sse4.1"))]
fn shade_row(frame: &ModelFrame, program: &scalar::Program, y: u32, row: &mut [u8]) {
    let clear = frame.clear.map(|v| unorm8(v as f32));
    let width = frame.width as usize;
    let kept = &frame.raster.kept[y as usize * width..][..width];
    let mut lanes = Lanes {
        tc: [[[0.0; 4]; 4]; BLOCK],
        xs: [0; BLOCK],
        len: 0,
    };
    let mut x = 0;
    while x < width {
        let t = kept[x];
        if t == NONE {
            row[4 * x..4 * x + 4].copy_from_slice(&clear);
            x += 1;
            continue;
        }
        let end = x + kept[x..].iter().take_while(|&&k| k == t).count();
        let tri = &frame.raster.triangles[t as usize];
        let corners = corners(frame.vertices, tri);
        while x < end {
            let k = (end - x).min(BLOCK - lanes.len);
            lanes.push_span(tri, &corners, y, x as u32, k);
            x += k;
            if lanes.len == BLOCK {
                lanes.flush(program, row);
            }
        }
    }
    lanes.flush(program, row);
}

impl ModelFrame<'_> {
    /// The reference image (RGBA8) by the fast path.
    pub(super) fn fast_image(&self) -> Vec<u8> {
        let mut image = vec![0u8; self.width as usize * self.height as usize * 4];
        self.fast_image_into(&mut image);
        image
    }

    /// The reference image into `image` (RGBA8, width x height), rows in parallel.
    pub(super) fn fast_image_into(&self, image: &mut [u8]) {
        let program = scalar::Program::of(&self.params, &self.textures);
        image
            .par_chunks_mut(self.width as usize * 4)
            .enumerate()
            .for_each(|(y, row)| shade_row(self, &program, y as u32, row));
    }
}
