//! Meshes with analytic surface frames (tangent, binormal, normal) and normal-map coordinates.

use glam::{DVec2, DVec3};

#[derive(Clone, Copy, Debug)]
pub struct MeshVertex {
    pub position: DVec3,
    pub tangent: DVec3,
    pub binormal: DVec3,
    pub normal: DVec3,
    pub uv: DVec2,
}

/// An indexed triangle list, counter-clockwise seen from the side the normals point to.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub vertices: Vec<MeshVertex>,
    pub indices: Vec<u32>,
}

impl Mesh {
    /// A square of side `side` in the object xy plane facing +z; the normal map covers it once.
    /// Its frame is the identity, so the normal map is an object-space one (`dot_product_reflect`).
    pub fn quad(side: f64) -> Self {
        let h = side / 2.0;
        let corners = [
            (-h, -h, 0.0, 0.0),
            (h, -h, 1.0, 0.0),
            (h, h, 1.0, 1.0),
            (-h, h, 0.0, 1.0),
        ];
        let vertices = corners
            .iter()
            .map(|&(x, y, u, v)| MeshVertex {
                position: DVec3::new(x, y, 0.0),
                tangent: DVec3::X,
                binormal: DVec3::Y,
                normal: DVec3::Z,
                uv: DVec2::new(u, v),
            })
            .collect();
        Self {
            vertices,
            indices: vec![0, 1, 2, 0, 2, 3],
        }
    }

    /// The SDK torus (bump_reflect_local_light.cpp): core radius `core`, tube radius `tube`,
    /// p = ((R + r cos rho) cos theta, (R + r cos rho) sin theta, r sin rho), with
    /// t = (-sin theta, cos theta, 0), b = (-cos theta sin rho, -sin theta sin rho, cos rho),
    /// n = t x b; normal-map coordinates (theta 2/pi, rho 1/pi), so the map repeats 4 x 2 times.
    pub fn torus(core: f64, tube: f64, theta_segments: u32, rho_segments: u32) -> Self {
        use std::f64::consts::{PI, TAU};
        let mut vertices = Vec::new();
        for i in 0..=theta_segments {
            let theta = TAU * f64::from(i) / f64::from(theta_segments);
            for j in 0..=rho_segments {
                let rho = TAU * f64::from(j) / f64::from(rho_segments);
                let (st, ct) = theta.sin_cos();
                let (sr, cr) = rho.sin_cos();
                let position =
                    DVec3::new((core + tube * cr) * ct, (core + tube * cr) * st, tube * sr);
                let tangent = DVec3::new(-st, ct, 0.0);
                let binormal = DVec3::new(-ct * sr, -st * sr, cr);
                vertices.push(MeshVertex {
                    position,
                    tangent,
                    binormal,
                    normal: tangent.cross(binormal),
                    uv: DVec2::new(theta * 2.0 / PI, rho / PI),
                });
            }
        }
        Self {
            indices: grid_indices(theta_segments, rho_segments),
            vertices,
        }
    }

    /// The offset_bump_mapping sphere: radius 1, `stacks` x `slices`, position
    /// (cos phi cos theta, sin phi, -cos phi sin theta), tangent d/dtheta, binormal d/dphi,
    /// normal = position; the normal map repeats 4 x 2 times.
    pub fn sphere(stacks: u32, slices: u32) -> Self {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        let mut vertices = Vec::new();
        for i in 0..=slices {
            let theta = TAU * f64::from(i) / f64::from(slices);
            for j in 0..=stacks {
                // Stop short of the poles, where the frame degenerates.
                let phi = -FRAC_PI_2 * 0.98 + PI * 0.98 * f64::from(j) / f64::from(stacks);
                let (st, ct) = theta.sin_cos();
                let (sp, cp) = phi.sin_cos();
                let position = DVec3::new(cp * ct, sp, -cp * st);
                vertices.push(MeshVertex {
                    position,
                    tangent: DVec3::new(-st, 0.0, -ct),
                    binormal: DVec3::new(-sp * ct, cp, sp * st),
                    normal: position,
                    uv: DVec2::new(theta / TAU * 4.0, (phi + FRAC_PI_2) / PI * 2.0),
                });
            }
        }
        Self {
            indices: grid_indices(slices, stacks),
            vertices,
        }
    }

    /// The bumpy_shiny_patch surface: a bicubic Bezier patch with control points
    /// (i - 1.5, j - 1.5, z_ij), the four inner z animated by `time` as in the SDK demo,
    /// evaluated on a `grid` x `grid` mesh. dp/du and dp/dv are the analytic derivatives (with
    /// the Bezier factor 3); T = dp/du, N = dp/du x dp/dv, B = N x T, all normalised.
    pub fn bezier_patch(time: f64, grid: u32) -> Self {
        let points = patch_control_points(time);
        let control = |i: usize, j: usize| points[i][j];
        let bernstein = |t: f64| {
            let s = 1.0 - t;
            [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
        };
        // d/dt of the cubic Bernstein basis: 3 times the quadratic basis differences.
        let d_bernstein = |t: f64| {
            let s = 1.0 - t;
            [
                -3.0 * s * s,
                3.0 * s * s - 6.0 * t * s,
                6.0 * t * s - 3.0 * t * t,
                3.0 * t * t,
            ]
        };
        let mut vertices = Vec::new();
        for a in 0..=grid {
            let u = f64::from(a) / f64::from(grid);
            for b in 0..=grid {
                let v = f64::from(b) / f64::from(grid);
                let (bu, bv, du, dv) = (bernstein(u), bernstein(v), d_bernstein(u), d_bernstein(v));
                let mut p = DVec3::ZERO;
                let mut pu = DVec3::ZERO;
                let mut pv = DVec3::ZERO;
                for i in 0..4 {
                    for j in 0..4 {
                        p += bu[i] * bv[j] * control(i, j);
                        pu += du[i] * bv[j] * control(i, j);
                        pv += bu[i] * dv[j] * control(i, j);
                    }
                }
                let tangent = pu.normalize();
                let normal = pu.cross(pv).normalize();
                vertices.push(MeshVertex {
                    position: p,
                    tangent,
                    binormal: normal.cross(tangent),
                    normal,
                    uv: DVec2::new(u * 2.0, v * 2.0),
                });
            }
        }
        Self {
            indices: grid_indices(grid, grid),
            vertices,
        }
    }
}

/// The patch's control points (i - 1.5, j - 1.5, z_ij), the four inner z animated by `time`
/// as in the SDK demo.
pub fn patch_control_points(time: f64) -> [[DVec3; 4]; 4] {
    let mut z = [[0.0f64; 4]; 4];
    z[1][2] = 2.0 * (3.0 * time).sin();
    z[2][2] = 2.1 * (3.2 * time).sin();
    z[1][1] = 1.3 * (3.5 * time).sin();
    z[2][1] = 3.3 * (2.3 * time).sin();
    std::array::from_fn(|i| {
        std::array::from_fn(|j| DVec3::new(i as f64 - 1.5, j as f64 - 1.5, z[i][j]))
    })
}

/// Two counter-clockwise triangles per cell of a (major + 1) x (minor + 1) vertex grid whose
/// minor index runs fastest; CCW seen from the side of d/dmajor x d/dminor.
fn grid_indices(major: u32, minor: u32) -> Vec<u32> {
    let stride = minor + 1;
    let mut indices = Vec::new();
    for i in 0..major {
        for j in 0..minor {
            let a = i * stride + j;
            let b = (i + 1) * stride + j;
            indices.extend_from_slice(&[a, b, b + 1, a, b + 1, a + 1]);
        }
    }
    indices
}
