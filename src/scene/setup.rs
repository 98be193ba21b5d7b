//! The per-vertex set-up, done once on the CPU as the paper's demos did with
//! NV_vertex_program: each technique's texture coordinates from the mesh, the placement and
//! the camera.

use glam::{DMat3, DMat4, DVec3};

use model::Vertex;

use super::mesh::MeshVertex;
use super::{Mesh, MeshSpec, NormalTransform, Scene};
use model::program::Technique;

impl Scene {
    pub fn modelview(&self) -> DMat4 {
        self.camera.view() * self.placement.model()
    }

    /// The matrix that carries normals into eye space: M^-T (upper 3x3) or, for the
    /// negative test, M itself.
    pub fn normal_matrix(&self) -> DMat3 {
        let m = DMat3::from_mat4(self.modelview());
        match self.normal_transform {
            NormalTransform::InverseTranspose => m.inverse().transpose(),
            NormalTransform::Modelview => m,
        }
    }
    /// Per-vertex set-up (the paper's NV_vertex_program work), per technique. Stage i gets
    /// texture coordinates tc[i]; the vertex shader passes them through.
    ///
    /// - reflect: stage 0 (s, t, 0, 1); stages 1..3 (T_i0, T_i1, T_i2, e_i), the rows of the
    ///   texel matrix T = C M^-T S and the unnormalized eye vector e = -C p_eye, with C the
    ///   eye -> cube rotation and S = [T B N] as columns (S = I on the quad).
    /// - per-vertex: stage 0 (r, 1) with r = C (u - 2 n (n.u)), u the normalized eye-space
    ///   position, n the unit eye-space normal (GL's REFLECTION_MAP texgen + texture matrix).
    /// - offset, offset-scale: stage 0 (s, t, 0, 1) of the DSDT map; stage 1 the sphere-map
    ///   coordinates 0.5 + 0.5 env_scale n_eye.xy of the vertex normal.
    /// - dot-texture-2d: stage 0 (s, t, 0, 1) of the (ds, dt, 1) map; stage 1 (M00, M01, s1),
    ///   stage 2 (M10, M11, t1), with (s1, t1) the sphere-map coordinates and M the per-vertex
    ///   derivative of those coordinates with respect to (ds, dt): the eye-space tangent and
    ///   binormal, scaled like the normal's xy.
    pub fn vertices(&self, mesh: &Mesh) -> Vec<Vertex> {
        if let MeshSpec::Vertices(explicit) = &self.mesh {
            // A ported test's raw stage inputs: no set-up at all.
            return explicit.vertices();
        }
        let modelview = self.modelview();
        let projection = self
            .camera
            .projection(f64::from(self.width) / f64::from(self.height));
        let normal_matrix = self.normal_matrix();
        let to_cube = self.camera.eye_to_cube();
        let half = 0.5 * self.env_scale;
        mesh.vertices
            .iter()
            .map(|v| {
                let eye = modelview * v.position.extend(1.0);
                let clip = projection * eye;
                let st = [v.uv.x as f32, v.uv.y as f32, 0.0, 1.0];
                let n_eye = normal_matrix * v.normal;
                let tc = match self.technique {
                    Technique::Reflect => {
                        let [r0, r1, r2] =
                            reflect_coordinates(to_cube, normal_matrix, eye.truncate(), v);
                        [st, r0, r1, r2]
                    }
                    Technique::PerVertex => {
                        let u = eye.truncate().normalize();
                        let n = n_eye.normalize();
                        let r = to_cube * (u - 2.0 * n * n.dot(u));
                        [
                            [r.x as f32, r.y as f32, r.z as f32, 1.0],
                            [0.0; 4],
                            [0.0; 4],
                            [0.0; 4],
                        ]
                    }
                    Technique::Offset | Technique::OffsetScale => {
                        let n = n_eye.normalize();
                        let env = [
                            (0.5 + half * n.x) as f32,
                            (0.5 + half * n.y) as f32,
                            0.0,
                            1.0,
                        ];
                        [st, env, [0.0; 4], [0.0; 4]]
                    }
                    Technique::DotTexture2d => {
                        let len = n_eye.length();
                        let n = n_eye / len;
                        let t = normal_matrix * v.tangent * (half / len);
                        let b = normal_matrix * v.binormal * (half / len);
                        let (s1, t1) = ((0.5 + half * n.x) as f32, (0.5 + half * n.y) as f32);
                        [
                            st,
                            [t.x as f32, b.x as f32, s1, 0.0],
                            [t.y as f32, b.y as f32, t1, 0.0],
                            [0.0; 4],
                        ]
                    }
                };
                Vertex {
                    clip: clip.as_vec4().to_array(),
                    tc,
                }
            })
            .collect()
    }
}

/// Stages 1 to 3's texture coordinates at one vertex: row i of the texel matrix
/// C·M⁻ᵀ·S in (s, t, r), with S = [T B N] the vertex's frame as columns, and component i of
/// the unnormalized eye vector E = -C p_eye in q. `normal_matrix` is M⁻ᵀ (or, for the negative
/// test, M), `to_cube` is C and `eye_position` is p_eye, the vertex in eye space.
pub fn reflect_coordinates(
    to_cube: DMat3,
    normal_matrix: DMat3,
    eye_position: DVec3,
    v: &MeshVertex,
) -> [[f32; 4]; 3] {
    let e = to_cube * -eye_position;
    let texel_matrix = to_cube * normal_matrix * DMat3::from_cols(v.tangent, v.binormal, v.normal);
    [0, 1, 2].map(|i| {
        let r = texel_matrix.row(i);
        [r.x as f32, r.y as f32, r.z as f32, e[i] as f32]
    })
}
