//! The reference image's fast path: the scene's program in f32, as the GLSL runs it, for the
//! pixels the rasteriser keeps. A row is cut into spans of one triangle; each span's attributes
//! come from the triangle's plane along the row (`Plane`), and the covered pixels gather into
//! blocks of `BLOCK` lanes that a kernel shades a stage at a time. Rows run in parallel
//! (rayon), and the row function is compiled for AVX2 and SSE4.1 beside the baseline, picked at
//! run time (multiversion): floor() becomes an instruction rather than a libm call, and the
//! kernels' loops over lanes become vector instructions.
//!
//! Two kernels: `lanes` runs the reflect program with every stage a loop across the lanes,
//! `scalar` any program a fragment at a time; the frame takes `lanes` where it covers the
//! program. Both agree with `shade::<f32>` to one 8-bit step on few pixels, and `lanes` gives
//! `scalar`'s bits (tests/fast_path.rs). Where the time goes: docs/bench.md, "The CPU model's
//! rate".

mod lanes;
mod scalar;

use multiversion::multiversion;
use rayon::prelude::*;

use super::raster::{ScreenTriangle, NONE};
use super::ModelFrame;
use crate::inputs::Vertex;

/// Pixels shaded together, a stage at a time. Measured on the bench's frame (one thread,
/// 3840x2160, AVX2): 64 lanes shade 10 % fewer pixels a second than 32, 128 fewer still, 16 as
/// many. (Not measured why: a row's last, partial block wastes fewer lanes, and the block's
/// arrays take half the cache.)
const BLOCK: usize = 32;

/// Lanes `push_span` writes at a time: a whole number of vectors, so that no scalar tail loop
/// runs after each of a short span's components (they were 3.5 % of the row function, perf
/// annotate at 3840x2160). A push of k lanes writes up to CHUNK - 1 past them: the padding of
/// `Lanes::tc` holds those, and the next push or no one reads them.
const CHUNK: usize = 8;

/// A block of covered pixels of one row, struct of arrays: `tc[4 k + c]` is component c of
/// coordinate set k as the fragment shader receives it (f32), `xs` the pixels' columns.
struct Lanes {
    tc: [[f32; BLOCK + CHUNK]; 16],
    xs: [u32; BLOCK],
    len: usize,
}

/// The kernel a frame's program runs on: `lanes` where it covers the program, else `scalar`.
enum Kernel<'a> {
    Lanes(lanes::Reflect<'a>),
    Scalar(scalar::Program<'a>),
}

impl<'a> Kernel<'a> {
    fn of(program: scalar::Program<'a>) -> Self {
        match lanes::Reflect::of(&program) {
            Some(k) => Kernel::Lanes(k),
            None => Kernel::Scalar(program),
        }
    }

    /// The coordinate components the program reads, bit 4 k + c for component c of set k.
    fn reads(&self) -> u16 {
        match self {
            Kernel::Lanes(k) => k.reads(),
            Kernel::Scalar(_) => u16::MAX,
        }
    }

    /// The colours of the block's lanes, RGBA8 packed little-endian.
    #[inline(always)]
    fn shade(&self, lanes: &Lanes, out: &mut [u32; BLOCK]) {
        match self {
            Kernel::Lanes(k) => k.shade(lanes, out),
            Kernel::Scalar(p) => {
                let n = lanes.len;
                let mut coords = [[[0.0f32; 4]; 4]; BLOCK];
                for (i, tc) in coords[..n].iter_mut().enumerate() {
                    for (c, v) in tc.as_flattened_mut().iter_mut().enumerate() {
                        *v = lanes.tc[c][i];
                    }
                }
                let mut colours = [[0.0f32; 4]; BLOCK];
                p.shade_block(&coords[..n], &mut colours[..n]);
                for (o, c) in out.iter_mut().zip(&colours[..n]) {
                    *o = pack(*c);
                }
            }
        }
    }
}

/// `to_unorm8`'s rounding: in f64, v * 255 + 0.5 is exact for an f32 v, and its floor is
/// taken through the bits of 2^52 + floor rather than a saturating `as`, which LLVM keeps
/// scalar (max/min send NaN to 0, as `to_unorm8`'s clamp and `as` do).
#[inline(always)]
#[allow(clippy::manual_clamp)] // clamp keeps NaN, which has no integer bits to take
fn unorm8(v: f32) -> u32 {
    const MAGIC: f64 = 4_503_599_627_370_496.0;
    let x = (f64::from(v.max(0.0).min(1.0)) * 255.0 + 0.5).floor();
    ((x + MAGIC).to_bits() - MAGIC.to_bits()) as u32
}

/// An RGBA colour as RGBA8, packed little-endian.
#[inline(always)]
fn pack(c: [f32; 4]) -> u32 {
    unorm8(c[0]) | unorm8(c[1]) << 8 | unorm8(c[2]) << 16 | unorm8(c[3]) << 24
}

impl Lanes {
    /// Appends pixels x0 .. x0 + k of row y, all of triangle `tri`: the attribute components in
    /// `reads` from the row's `Plane` in f64, rounded to f32 as the shader receives them. Against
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
        reads: u16,
    ) {
        let start = self.len;
        let py = f64::from(y) + 0.5;
        let plane = Plane::of(tri, corners, py);
        for j in (0..k).step_by(CHUNK) {
            let mut p = [0.0f64; CHUNK];
            let mut r = [0.0f64; CHUNK];
            for (i, (p, r)) in p.iter_mut().zip(&mut r).enumerate() {
                *p = f64::from(x0) + (j + i) as f64 + 0.5;
                *r = 1.0 / (plane.d[0] + *p * plane.d[1]);
            }
            for (c, tc) in self
                .tc
                .iter_mut()
                .enumerate()
                .filter(|(c, _)| reads & 1 << c != 0)
            {
                let (n0, n1) = (plane.n[0][c], plane.n[1][c]);
                let out = &mut tc[start + j..start + j + CHUNK];
                for ((v, p), r) in out.iter_mut().zip(&p).zip(&r) {
                    *v = ((n0 + p * n1) * r) as f32;
                }
            }
        }
        for (x, px) in self.xs[start..start + k].iter_mut().zip(x0..) {
            *x = px;
        }
        self.len += k;
    }

    /// Shades the waiting pixels into `row` and empties the block.
    #[inline(always)]
    fn flush(&mut self, kernel: &Kernel, row: &mut [u8]) {
        let mut out = [0u32; BLOCK];
        kernel.shade(self, &mut out);
        for (&x, c) in self.xs[..self.len].iter().zip(&out) {
            let x = x as usize;
            row[4 * x..4 * x + 4].copy_from_slice(&c.to_le_bytes());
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
fn shade_row(frame: &ModelFrame, kernel: &Kernel, y: u32, row: &mut [u8]) {
    let clear = pack(frame.clear.map(|v| v as f32)).to_le_bytes();
    let width = frame.width as usize;
    let kept = &frame.raster.kept[y as usize * width..][..width];
    let mut lanes = Lanes {
        tc: [[0.0; BLOCK + CHUNK]; 16],
        xs: [0; BLOCK],
        len: 0,
    };
    let reads = kernel.reads();
    let mut x = 0;
    while x < width {
        let t = kept[x];
        let end = x + run_length(&kept[x..], t);
        if t == NONE {
            for pixel in row[4 * x..4 * end].chunks_exact_mut(4) {
                pixel.copy_from_slice(&clear);
            }
            x = end;
            continue;
        }
        let tri = &frame.raster.triangles[t as usize];
        let corners = corners(frame.vertices, tri);
        while x < end {
            let k = (end - x).min(BLOCK - lanes.len);
            lanes.push_span(tri, &corners, y, x as u32, k, reads);
            x += k;
            if lanes.len == BLOCK {
                lanes.flush(kernel, row);
            }
        }
    }
    lanes.flush(kernel, row);
}

/// How many of `kept`, from its start, hold `t`: sixteen at a time (a compare and a mask on
/// vectors), then one by one. The scan passes every pixel of the frame, background included,
/// and one at a time it was 4 % of the reference image's time at 3840x2160 (perf annotate).
#[inline(always)]
fn run_length(kept: &[u32], t: u32) -> usize {
    let mut n = 0;
    for chunk in kept.chunks_exact(16) {
        let chunk: &[u32; 16] = chunk.try_into().expect("chunks of 16");
        if chunk.iter().fold(true, |all, &k| all & (k == t)) {
            n += 16;
        } else {
            break;
        }
    }
    n + kept[n..].iter().take_while(|&&k| k == t).count()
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
        let kernel = Kernel::of(scalar::Program::of(&self.params, &self.textures));
        self.shade_rows(&kernel, image);
    }

    /// Whether the scene's program runs on the lane kernel.
    pub fn on_lanes(&self) -> bool {
        let program = scalar::Program::of(&self.params, &self.textures);
        matches!(Kernel::of(program), Kernel::Lanes(_))
    }

    /// The reference image by the per-fragment kernel alone: what the lane kernel must give
    /// bit for bit (tests/fast_path.rs).
    pub fn scalar_image(&self) -> Vec<u8> {
        let mut image = vec![0u8; self.width as usize * self.height as usize * 4];
        let kernel = Kernel::Scalar(scalar::Program::of(&self.params, &self.textures));
        self.shade_rows(&kernel, &mut image);
        image
    }

    fn shade_rows(&self, kernel: &Kernel, image: &mut [u8]) {
        image
            .par_chunks_mut(self.width as usize * 4)
            .enumerate()
            .for_each(|(y, row)| shade_row(self, kernel, y as u32, row));
    }
}
