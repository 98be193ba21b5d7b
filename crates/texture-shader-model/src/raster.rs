//! Rasterisation by the Vulkan rules ("Rasterization", "Basic Polygon Rasterization"): vertex
//! positions snapped to subPixelPrecisionBits, coverage sampled at pixel centres with the
//! top-left rule, back faces culled by the sign of the framebuffer area, depth test LESS, and
//! perspective-correct barycentrics.
//!
//! Besides the fragments the rules produce, it reports the *near-edge* ones: a pixel centre
//! within `edge_epsilon` of an edge may belong to either triangle, or to none, on another
//! implementation, because snapping and edge evaluation order are implementation details.

use crate::inputs::Vertex;

/// A triangle in framebuffer coordinates (y down), with what interpolation needs.
#[derive(Clone, Debug)]
pub struct ScreenTriangle {
    /// The triangle's vertex indices.
    pub vertices: [usize; 3],
    /// The snapped window-space positions.
    pub p: [[f64; 2]; 3],
    /// The positions before snapping: an implementation may set up attribute planes from
    /// either.
    pub exact: [[f64; 2]; 3],
    /// The window-space depths.
    pub z: [f64; 3],
    /// 1 / w of each vertex (perspective-correct interpolation).
    pub inv_w: [f64; 3],
    /// Twice the signed area in the canonical orientation (always > 0 after set-up).
    pub area2: f64,
    /// The sign of the framebuffer area (front or back facing) may differ on another
    /// implementation, whose vertices snap another way: it may draw the triangle or cull it,
    /// so its fragments are alternatives, never sure coverage.
    pub culling_in_doubt: bool,
    /// This model culls the triangle (back-facing, or of zero area) but another implementation
    /// may draw it: its fragments are alternatives only.
    pub culled_here: bool,
}

/// One fragment of a triangle at a pixel.
#[derive(Clone, Copy, Debug)]
pub struct Fragment {
    /// The index of its triangle in `Raster::triangles`.
    pub triangle: usize,
    /// Perspective-correct barycentric weights of the triangle's three vertices.
    pub bary: [f64; 3],
    /// Screen-space (linear) barycentrics, the weights of depth and of derivatives.
    pub lambda: [f64; 3],
    /// The interpolated depth.
    pub depth: f64,
    /// Covered by the top-left rule on this model's snapped positions.
    pub covered: bool,
    /// Distance in pixels from the pixel centre to the nearest edge of the triangle.
    pub edge_distance: f64,
}

/// What may be visible at a pixel.
#[derive(Clone, Debug, Default)]
pub struct PixelCoverage {
    /// The fragment this model's rules keep (nearest covered one), if any.
    pub nominal: Option<Fragment>,
    /// Other fragments another conformant rasteriser may keep: near-edge fragments not hidden
    /// behind a surely covering one.
    pub alternatives: Vec<Fragment>,
    /// No fragment surely covers the pixel, so the clear colour may show.
    pub background_possible: bool,
}

/// A mesh's coverage: which fragments may land at each pixel.
pub struct Raster {
    /// The framebuffer width in pixels.
    pub width: u32,
    /// The framebuffer height in pixels.
    pub height: u32,
    /// The triangles after set-up.
    pub triangles: Vec<ScreenTriangle>,
    /// Each pixel's coverage, row by row.
    pub pixels: Vec<PixelCoverage>,
    /// Each pixel's nominal triangle, `NONE` where none is kept: the 4 bytes a pixel of the
    /// reference image needs (`PixelCoverage` is over 100); the fast path recomputes the
    /// attributes from the triangle.
    pub kept: Vec<u32>,
}

/// No triangle kept at a pixel of `Raster::kept`.
pub const NONE: u32 = u32::MAX;

fn snap(v: f64, bits: u32) -> f64 {
    let scale = f64::from(1u32 << bits);
    (v * scale).round() / scale
}

/// Edge function of a -> b at p; > 0 inside a canonically oriented triangle.
fn edge(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Top-left rule with y down: a top edge is horizontal with the interior below it, a left
/// edge has the interior to its right. In the canonical orientation that is dy == 0 && dx > 0,
/// or dy < 0.
fn is_top_left(a: [f64; 2], b: [f64; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    (dy == 0.0 && dx > 0.0) || dy < 0.0
}

impl Raster {
    /// `edge_epsilon` in pixels; `cull_back` culls triangles whose framebuffer area is negative
    /// for FRONT_FACE_COUNTER_CLOCKWISE (Vulkan "Basic Polygon Rasterization", a = -1/2 sum...).
    pub fn new(
        vertices: &[Vertex],
        indices: &[u32],
        width: u32,
        height: u32,
        sub_pixel_bits: u32,
        cull_back: bool,
        edge_epsilon: f64,
    ) -> Self {
        let screen = screen_vertices(vertices, width, height, sub_pixel_bits);
        let triangles = set_up_triangles(vertices, indices, &screen, cull_back, edge_epsilon);
        let pixels: Vec<PixelCoverage> = scan(&triangles, width, height, edge_epsilon)
            .into_iter()
            .map(|frags| resolve(&frags, edge_epsilon))
            .collect();
        let kept = pixels
            .iter()
            .map(|p| p.nominal.map_or(NONE, |f| f.triangle as u32))
            .collect();
        Self {
            width,
            height,
            triangles,
            pixels,
            kept,
        }
    }

    /// The coverage of pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> &PixelCoverage {
        &self.pixels[(y * self.width + x) as usize]
    }
}

/// A triangle's tilt (`ScreenTriangle::snap_tilt`) beyond which its attribute planes, set up
/// from vertices snapped another way, may differ by more than a quarter of their own slope:
/// its barycentrics are ill-conditioned, and a pixel it covers may show any mix of its
/// vertices' attributes.
pub const ILL_CONDITIONED_TILT: f64 = 0.25;

impl ScreenTriangle {
    /// How much the triangle's attribute gradients may tilt, relative, because its vertices
    /// may be snapped another way ("Rasterization" leaves the rule open: a vertex lies within
    /// one sub-pixel unit ε of its exact position either way). With E the triangle's two
    /// shorter edges as columns, the gradient g of an affine attribute solves Eᵀg = Δf, so to
    /// first order |Δg| <= |g| ‖E⁻¹‖ ‖ΔE‖ with ‖ΔE‖ <= 2√2 ε (each edge moves by 2ε at most)
    /// and ‖E⁻¹‖ = 1/σ_min <= √(|e1|² + |e2|²) / |det E|.
    pub fn snap_tilt(&self, sub_pixel_bits: u32) -> f64 {
        let eps = 2f64.powi(-(sub_pixel_bits as i32));
        let [a, b, c] = self.p;
        let len2 = |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2);
        let mut edges = [len2(a, b), len2(b, c), len2(c, a)];
        edges.sort_by(f64::total_cmp);
        let det = self.area2.abs();
        if det == 0.0 {
            return f64::INFINITY;
        }
        2.0 * std::f64::consts::SQRT_2 * eps * (edges[0] + edges[1]).sqrt() / det
    }

    /// Whether another snapping may move the triangle's attributes anywhere among its
    /// vertices' (`ILL_CONDITIONED_TILT`).
    pub fn ill_conditioned(&self, sub_pixel_bits: u32) -> bool {
        self.snap_tilt(sub_pixel_bits) > ILL_CONDITIONED_TILT
    }

    /// Perspective-correct barycentrics at (x, y) from the unsnapped positions.
    pub fn exact_bary(&self, x: f64, y: f64) -> Option<[f64; 3]> {
        let p = [x, y];
        let [a, b, c] = self.exact;
        let area = edge(a, b, c);
        if area == 0.0 {
            return None;
        }
        let e = [edge(b, c, p), edge(c, a, p), edge(a, b, p)];
        let persp = [0, 1, 2].map(|i| e[i] / area * self.inv_w[i]);
        let sum: f64 = persp.iter().sum();
        (sum != 0.0).then(|| persp.map(|v| v / sum))
    }

    /// The fragment of this triangle at framebuffer point (x, y), covered or not; `None` only
    /// far outside (more than the bounding-box margin).
    pub fn fragment_at(&self, index: usize, x: f64, y: f64) -> Option<Fragment> {
        let p = [x, y];
        let [a, b, c] = self.p;
        // e0 is the edge opposite vertex 0, so e0 / area is vertex 0's barycentric weight.
        let e = [edge(b, c, p), edge(c, a, p), edge(a, b, p)];
        let edges = [(b, c), (c, a), (a, b)];
        let mut covered = true;
        let mut distance = f64::INFINITY;
        for (k, &(from, to)) in edges.iter().enumerate() {
            let inside = e[k] > 0.0 || (e[k] == 0.0 && is_top_left(from, to));
            covered &= inside;
            let len = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2)).sqrt();
            distance = distance.min(e[k].abs() / len);
        }
        if self.area2 == 0.0 {
            // Of zero area here, drawn elsewhere (culling in doubt): no interior, so never
            // covered; as an alternative it may lie in front of anything it reaches, and its
            // attributes are anything among its vertices' (`ill_conditioned`).
            let depth = self.z.iter().copied().fold(f64::INFINITY, f64::min);
            return Some(Fragment {
                triangle: index,
                bary: [1.0 / 3.0; 3],
                lambda: [1.0 / 3.0; 3],
                depth,
                covered: false,
                edge_distance: 0.0,
            });
        }
        let lambda = e.map(|v| v / self.area2);
        let persp = [0, 1, 2].map(|i| lambda[i] * self.inv_w[i]);
        let sum: f64 = persp.iter().sum();
        if sum == 0.0 {
            return None;
        }
        let bary = persp.map(|v| v / sum);
        let depth = lambda[0] * self.z[0] + lambda[1] * self.z[1] + lambda[2] * self.z[2];
        Some(Fragment {
            triangle: index,
            bary,
            lambda,
            depth,
            covered,
            edge_distance: distance,
        })
    }
}

/// Perspective-correct interpolation of the four texture-coordinate sets.
pub fn interpolate(vertices: &[Vertex], tri: &ScreenTriangle, bary: [f64; 3]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for (k, &vi) in tri.vertices.iter().enumerate() {
        for (set, tc) in vertices[vi].tc.iter().enumerate() {
            for c in 0..4 {
                out[set][c] += bary[k] * f64::from(tc[c]);
            }
        }
    }
    out
}

/// A vertex on the screen: its snapped position, depth, 1/w and unsnapped position.
type ScreenVertex = ([f64; 2], f64, f64, [f64; 2]);

/// Every vertex through the perspective divide and the viewport transform in f32 like the
/// GPU's, then snapped to the sub-pixel grid (Vulkan "Rasterization", subPixelPrecisionBits).
fn screen_vertices(vertices: &[Vertex], width: u32, height: u32, bits: u32) -> Vec<ScreenVertex> {
    vertices
        .iter()
        .map(|v| {
            let [x, y, z, w] = v.clip;
            let (xd, yd, zd) = (x / w, y / w, z / w);
            let xf = (xd * 0.5 + 0.5) * width as f32;
            let yf = (yd * 0.5 + 0.5) * height as f32;
            let p = [snap(f64::from(xf), bits), snap(f64::from(yf), bits)];
            (
                p,
                f64::from(zd),
                1.0 / f64::from(w),
                [f64::from(xf), f64::from(yf)],
            )
        })
        .collect()
}

/// The triangles that survive culling (Vulkan "Basic Polygon Rasterization": zero area, and
/// back faces with CCW front faces), each turned so its edge functions are positive inside.
fn set_up_triangles(
    vertices: &[Vertex],
    indices: &[u32],
    screen: &[ScreenVertex],
    cull_back: bool,
    epsilon: f64,
) -> Vec<ScreenTriangle> {
    let mut triangles = Vec::new();
    for tri in indices.chunks_exact(3) {
        let idx = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if idx.iter().any(|&i| vertices[i].clip[3] <= 0.0) {
            // Scenes keep every vertex in front of the eye; clipping is not modelled.
            continue;
        }
        let p = idx.map(|i| screen[i].0);
        // Vulkan's a = -1/2 sum(x_i y_{i+1} - x_{i+1} y_i); a > 0 is front-facing with CCW.
        let a = -0.5
            * (0..3)
                .map(|i| {
                    let j = (i + 1) % 3;
                    p[i][0] * p[j][1] - p[j][0] * p[i][1]
                })
                .sum::<f64>();
        // Every vertex within `epsilon` of where this model snapped it moves twice the area
        // by at most the opposite edge's length times epsilon each, plus the product terms:
        // inside that the sign, and so the culling, is another implementation's call.
        let perimeter: f64 = (0..3)
            .map(|i| {
                let j = (i + 1) % 3;
                ((p[j][0] - p[i][0]).powi(2) + (p[j][1] - p[i][1]).powi(2)).sqrt()
            })
            .sum();
        let in_doubt = (2.0 * a).abs() <= perimeter * epsilon + 3.0 * epsilon * epsilon;
        let culled_here = a == 0.0 || (cull_back && a < 0.0);
        if culled_here && !in_doubt {
            continue;
        }
        let mut order = idx;
        if edge(p[0], p[1], p[2]) < 0.0 {
            order.swap(1, 2);
        }
        let p = order.map(|i| screen[i].0);
        triangles.push(ScreenTriangle {
            vertices: order,
            p,
            exact: order.map(|i| screen[i].3),
            z: order.map(|i| screen[i].1),
            inv_w: order.map(|i| screen[i].2),
            area2: edge(p[0], p[1], p[2]),
            culling_in_doubt: in_doubt,
            culled_here,
        });
    }
    triangles
}

/// Each pixel's fragments: those whose centre is covered, and those within `edge_epsilon` of
/// an edge (which a device may or may not cover).
fn scan(
    triangles: &[ScreenTriangle],
    width: u32,
    height: u32,
    edge_epsilon: f64,
) -> Vec<Vec<Fragment>> {
    let mut raw: Vec<Vec<Fragment>> = vec![Vec::new(); (width * height) as usize];
    for (t, tri) in triangles.iter().enumerate() {
        let min =
            |c: usize| tri.p.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min) - edge_epsilon;
        let max =
            |c: usize| tri.p.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max) + edge_epsilon;
        let (min_x, max_x, min_y, max_y) = (min(0), max(0), min(1), max(1));
        if min_x > f64::from(width) || min_y > f64::from(height) || max_x < 0.0 || max_y < 0.0 {
            continue;
        }
        let x0 = (min_x - 0.5).floor().max(0.0) as u32;
        let y0 = (min_y - 0.5).floor().max(0.0) as u32;
        let x1 = ((max_x - 0.5).ceil().max(0.0) as u32).min(width.saturating_sub(1));
        let y1 = ((max_y - 0.5).ceil().max(0.0) as u32).min(height.saturating_sub(1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                if let Some(mut f) = tri.fragment_at(t, f64::from(x) + 0.5, f64::from(y) + 0.5) {
                    if f.covered || f.edge_distance < edge_epsilon {
                        // A triangle whose culling is in doubt covers nothing surely; one
                        // this model culls is never its own choice.
                        if tri.culling_in_doubt {
                            f.edge_distance = 0.0;
                        }
                        if tri.culled_here {
                            f.covered = false;
                        }
                        raw[(y * width + x) as usize].push(f);
                    }
                }
            }
        }
    }
    raw
}

/// One pixel's coverage: the fragment the depth test keeps (LESS in draw order, so an equal
/// depth keeps the earlier one), and the edge fragments that could have won instead.
fn resolve(frags: &[Fragment], edge_epsilon: f64) -> PixelCoverage {
    let mut nominal: Option<Fragment> = None;
    for f in frags.iter().filter(|f| f.covered) {
        if nominal.is_none_or(|n| f.depth < n.depth) {
            nominal = Some(*f);
        }
    }
    let sure_depth = frags
        .iter()
        .filter(|f| f.covered && f.edge_distance >= edge_epsilon)
        .map(|f| f.depth)
        .fold(f64::INFINITY, f64::min);
    // Any fragment not behind a surely covering one may be the one another implementation
    // keeps: the near-edge ones in front, and the sure one itself where the nearest covered
    // fragment is only near an edge.
    let alternatives = frags
        .iter()
        .filter(|f| f.depth <= sure_depth)
        .filter(|f| nominal.is_none_or(|n| n.triangle != f.triangle))
        .copied()
        .collect();
    PixelCoverage {
        nominal,
        alternatives,
        background_possible: sure_depth == f64::INFINITY,
    }
}
