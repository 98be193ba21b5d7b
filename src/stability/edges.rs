//! Where the arithmetic meets its edges: a near-singular modelview (on the CPU) and cube-map
//! lookups exactly on face edges and corners.

use anyhow::Result;
use glam::DMat3;
use serde::{Deserialize, Serialize};

use crate::scene::{Mesh, Scene, SceneKind};
use crate::vk::Context;
use crate::Prepared;
use model::program::Technique;
use model::texture::{CubeMap, NormalFormat};
use model::Filter;
use model::Vertex;

/// The near-singular modelview case, on the CPU: M = R diag(1, 1, 1/c) R' for condition numbers
/// c up to 1e6, M^-T in f32 (glam) against f64, and the largest angle this moves R by over a set
/// of normals and eyes. Returns (condition number, max angle in radians, the largest of the
/// per-normal first-order bounds of `reflection_bound`) per c.
pub fn near_singular_modelview() -> Vec<(f64, f64, f64)> {
    let rot = DMat3::from_axis_angle(glam::DVec3::new(0.3, 1.0, 0.2).normalize(), 0.7);
    let normals: Vec<glam::DVec3> = (0..64)
        .map(|i| {
            let a = i as f64 * 0.37;
            glam::DVec3::new(a.sin() * 0.6, (a * 1.7).cos() * 0.6, 1.0).normalize()
        })
        .collect();
    let eyes = [
        glam::DVec3::new(0.2, 0.3, 1.0),
        glam::DVec3::new(-0.6, 0.1, 0.8),
    ];
    [1e2, 1e4, 1e6]
        .into_iter()
        .map(|c| {
            let m =
                rot * DMat3::from_diagonal(glam::DVec3::new(1.0, 1.0, 1.0 / c)) * rot.transpose();
            let exact = m.inverse().transpose();
            let single = m.as_mat3().inverse().transpose().as_dmat3();
            let (mut worst, mut bound): (f64, f64) = (0.0, 0.0);
            for n in &normals {
                bound = bound.max(reflection_bound(m, exact, *n));
                for e in &eyes {
                    let r = |t: DMat3| {
                        let np = t * *n;
                        (2.0 * np * np.dot(*e) / np.dot(np) - *e).normalize()
                    };
                    worst = worst.max(r(exact).angle_between(r(single)));
                }
            }
            (c, worst, bound)
        })
        .collect()
}

/// The first-order bound on the angle between R from M^-T computed in f32 and R from the exact
/// M^-T, for normal `n` (docs/error-bounds.md section 5). With u = 2^-24 and T = M^-T:
/// - rounding M to f32 (|dM| <= u |M| per entry) moves T n by -T dM' (T n) to first order,
///   whose part across T n is at most |P T| |dM| |T n| (P projects across T n);
/// - glam's inverse is cofactors (2x2 determinants ad - bc, each off by at most
///   2u (|ad| + |bc|)) scaled by 1/det and rounded once more (u |T| per entry); an error in
///   det scales every entry alike and so turns no direction;
/// - turning n' by an angle t turns R = 2 (n.e) n - e by at most 2t (|dR| <= 2 |e| t, |R| = |e|).
///
/// So the angle is at most 2 (|P T| u |M| + |E| |n| / |T n|), E the entrywise cofactor and
/// scaling error, to first order; the higher orders of (M + dM)^-1's series add at most a
/// factor 1 / (1 - q), q = |T| u |M| (0.1 at c = 1e6). Frobenius norms throughout.
fn reflection_bound(m: DMat3, t: DMat3, n: glam::DVec3) -> f64 {
    let u = 2f64.powi(-24);
    let tn = t * n;
    let unit = tn / tn.length();
    let across = DMat3::IDENTITY - outer(unit, unit);
    let frobenius = |a: DMat3| a.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt();
    let rounding_m = frobenius(across * t) * u * frobenius(m);
    // Entry (i, j) of T is cofactor (j, i) of M over det; `cols` indexes M's entries.
    let cols = m.to_cols_array_2d();
    let at = |r: usize, c: usize| cols[c][r];
    let inv_det = 1.0 / m.determinant().abs();
    let mut error_n = glam::DVec3::ZERO;
    for i in 0..3 {
        for j in 0..3 {
            // Cofactor (i, j) of M (T = cof(M), as M^-T is cof(M) / det).
            let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
            let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
            let terms = (at(r0, c0) * at(r1, c1)).abs() + (at(r0, c1) * at(r1, c0)).abs();
            let entry = 2.0 * u * terms * inv_det + u * t.col(j)[i].abs();
            error_n[i] += entry * n[j].abs();
        }
    }
    let q = frobenius(t) * u * frobenius(m);
    2.0 * (rounding_m + error_n.length() / tn.length()) / (1.0 - q)
}

fn outer(a: glam::DVec3, b: glam::DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Directions on cube edges and corners, and with -0.0 components, looked up by the per-vertex
/// program (no guard) with NEAREST filtering; which face the device chose is found by matching
/// the pixel against each face's texel there.
pub const TIE_DIRECTIONS: [[f32; 3]; 9] = [
    [1.0, 1.0, 0.3],
    [1.0, 0.3, 1.0],
    [0.3, 1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, -1.0],
    [1.0, -1.0, -1.0],
    [-0.0, 1.0, 0.5],
    [0.5, -0.0, -1.0],
    [0.0, 0.0, -0.0],
];

/// One tie direction's outcome: the faces the spec allows and the one the device took.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TieOutcome {
    pub direction: [f32; 3],
    pub allowed: Vec<usize>,
    pub chosen: Vec<usize>,
    pub accepted: bool,
    /// The pixel the device drew, RGBA8, to compare by hand with each face's texel there.
    pub pixel: [u8; 4],
    /// The corner texels of any face that equal the pixel, e.g. "+X (15, 0)": what a pixel of
    /// no allowed face's NEAREST texel read instead.
    pub texels: Vec<String>,
}

/// The corner texels of `cube` (any face) within one step of `pixel`.
fn corner_texels_like(cube: &CubeMap, pixel: &[u8]) -> Vec<String> {
    const SIGNED: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];
    let last = cube.size - 1;
    let mut out = Vec::new();
    for (f, name) in SIGNED.iter().enumerate() {
        for (i, j) in [(0, 0), (last, 0), (0, last), (last, last)] {
            let t = cube.texel(f, i, j);
            if (0..4).all(|k| (t[k] * 255.0 - f64::from(pixel[k])).abs() <= 1.0) {
                out.push(format!("{name} ({i}, {j})"));
            }
        }
    }
    out
}

pub fn cube_ties(ctx: &Context) -> Result<Vec<TieOutcome>> {
    use model::sample::candidate_faces;
    use model::texture::face_coords;
    let cube = CubeMap::procedural(16);
    let mut out = Vec::new();
    for d in TIE_DIRECTIONS {
        let mut scene = Scene::new(
            SceneKind::Quad,
            Technique::PerVertex,
            NormalFormat::Rgb8,
            8,
            8,
        )?;
        scene.filter = Filter::Nearest.into();
        let tc0 = [d[0], d[1], d[2], 1.0];
        let v = |x: f32, y: f32| Vertex {
            clip: [x, y, 0.5, 1.0],
            tc: [tc0, [0.0; 4], [0.0; 4], [0.0; 4]],
        };
        let p = Prepared {
            scene,
            mesh: Mesh {
                vertices: Vec::new(),
                indices: vec![0, 3, 2, 0, 2, 1],
            },
            vertices: vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
            object_vertices: Vec::new(),
            setup_block: None,
            stage0: None,
            mag: None,
            cube: Some(cube.clone()),
            env: None,
            chains: Default::default(),
        };
        let frame = crate::render(ctx, &p)?;
        let pixel = &frame.rgba[..4];
        let r = d.map(f64::from);
        let zero = r.iter().all(|c| *c == 0.0);
        // The faces whose NEAREST texel at this direction (clamped to the face) is the pixel.
        let chosen: Vec<usize> = (0..6)
            .filter(|&f| {
                let (_, _, ma) = model::texture::face_components(f, r);
                let st = if ma > 0.0 {
                    face_coords(f, r)
                } else {
                    [0.5, 0.5]
                };
                let t = model::sample::cube_nearest(&cube, f, st.map(|c| c.clamp(0.0, 1.0)));
                (0..4).all(|k| (t[k] * 255.0 - f64::from(pixel[k])).abs() <= 1.0)
            })
            .collect();
        let allowed = if zero {
            (0..6).collect()
        } else {
            candidate_faces(r, model::coordinate_error())
        };
        // The spec selects no face for the zero vector ("Cube Map Face Selection" needs a
        // largest component) and the CTS's verifier accepts any result there
        // (getPossibleCubeFaces returns none): any colour.
        let accepted = zero || chosen.iter().any(|f| allowed.contains(f));
        out.push(TieOutcome {
            direction: d,
            allowed,
            chosen,
            accepted,
            pixel: [pixel[0], pixel[1], pixel[2], pixel[3]],
            texels: corner_texels_like(&cube, pixel),
        });
    }
    Ok(out)
}
