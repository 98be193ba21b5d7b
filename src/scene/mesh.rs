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
        let stride = rho_segments + 1;
        let mut indices = Vec::new();
        for i in 0..theta_segments {
            for j in 0..rho_segments {
                let a = i * stride + j;
                let b = (i + 1) * stride + j;
                indices.extend_from_slice(&[a, b, b + 1, a, b + 1, a + 1]);
            }
        }
        Self { vertices, indices }
    }
}
