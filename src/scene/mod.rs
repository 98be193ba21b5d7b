//! Scenes as plain data: a mesh with its surface frames, a camera, a modelview, the textures, and
//! the texture-shader program the scene declares. `Scene::vertices` does the per-vertex set-up
//! (the paper's NV_vertex_program work) once, for the GPU and the CPU model alike.

pub mod mesh;

use anyhow::{bail, Result};
use glam::{DMat3, DMat4, DVec3};

use crate::program::Program;
use crate::texture::{CubeMap, HeightField, NormalFormat, Texture2d};
pub use mesh::Mesh;

/// One vertex as the vertex shader reads it: clip-space position, then the (s, t, r, q) of
/// texture-shader stages 0..3. `#[repr(C)]` because its bytes are the vertex buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    pub clip: [f32; 4],
    pub tc: [[f32; 4]; 4],
}

/// Which matrix carries normals into cube-map (eye) space. Only `InverseTranspose` is right
/// (the paper: "the upper 3x3 of the inverse transpose of the MODELVIEW matrix");
/// `Modelview` is the classic mistake, kept so a negative test can show the comparator failing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalTransform {
    InverseTranspose,
    Modelview,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneKind {
    /// `dot_product_reflect`: one bumpy reflective quad, object-space normal map.
    Quad,
    /// `dot_product_reflect_torus`: tangent-space normal map, T = M^-T S.
    Torus,
}

impl SceneKind {
    pub const ALL: [SceneKind; 2] = [SceneKind::Quad, SceneKind::Torus];

    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Quad => "quad",
            SceneKind::Torus => "torus",
        }
    }

    pub fn parse(name: &str) -> Result<Self> {
        match Self::ALL.into_iter().find(|k| k.name() == name) {
            Some(k) => Ok(k),
            None => {
                let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
                bail!(
                    "unknown scene {name:?}; the scenes are: {}",
                    names.join(", ")
                )
            }
        }
    }
}

/// The camera: a perspective projection looking down -z from the eye-space origin.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub fov_y_degrees: f64,
    pub near: f64,
    pub far: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 20.0,
        }
    }
}

impl Camera {
    /// Vulkan clip space: depth in [0, 1], and y negated so eye-space +y is up in the image
    /// (framebuffer y grows downwards, Vulkan "Coordinate Transformations").
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let p = DMat4::perspective_rh(self.fov_y_degrees.to_radians(), aspect, self.near, self.far);
        DMat4::from_diagonal(glam::DVec4::new(1.0, -1.0, 1.0, 1.0)) * p
    }
}

/// Object placement: modelview = translate * rotate_y * rotate_x * scale. A non-uniform scale
/// makes M^-T differ from M.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    pub translate: DVec3,
    pub rotate_x_degrees: f64,
    pub rotate_y_degrees: f64,
    pub scale: DVec3,
}

impl Placement {
    pub fn modelview(&self) -> DMat4 {
        DMat4::from_translation(self.translate)
            * DMat4::from_rotation_y(self.rotate_y_degrees.to_radians())
            * DMat4::from_rotation_x(self.rotate_x_degrees.to_radians())
            * DMat4::from_scale(self.scale)
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub kind: SceneKind,
    pub program: Program,
    pub normal_format: NormalFormat,
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub placement: Placement,
    pub normal_transform: NormalTransform,
    pub bump_scale: f64,
    pub normal_map_size: u32,
    pub cube_size: u32,
    pub seed: u64,
}

impl Scene {
    pub fn preset(kind: SceneKind, normal_format: NormalFormat, width: u32, height: u32) -> Self {
        let placement = match kind {
            SceneKind::Quad => Placement {
                translate: DVec3::new(0.0, 0.0, -3.2),
                rotate_x_degrees: -35.0,
                rotate_y_degrees: 25.0,
                scale: DVec3::new(1.25, 0.8, 1.0),
            },
            SceneKind::Torus => Placement {
                translate: DVec3::new(0.0, 0.0, -2.2),
                rotate_x_degrees: -55.0,
                rotate_y_degrees: 20.0,
                scale: DVec3::new(1.0, 1.0, 1.6),
            },
        };
        Self {
            kind,
            program: Program::TRUE_REFLECTIVE,
            normal_format,
            width,
            height,
            camera: Camera::default(),
            placement,
            normal_transform: NormalTransform::InverseTranspose,
            bump_scale: 1.0,
            normal_map_size: 256,
            cube_size: 128,
            seed: 7,
        }
    }

    pub fn name(&self) -> String {
        format!("{}.{}", self.kind.name(), self.normal_format.name())
    }

    pub fn mesh(&self) -> Mesh {
        match self.kind {
            SceneKind::Quad => Mesh::quad(2.0),
            SceneKind::Torus => Mesh::torus(0.5, 0.25, 40, 40),
        }
    }

    pub fn normal_map(&self) -> Texture2d {
        let height = HeightField::procedural(self.normal_map_size, self.seed);
        self.normal_format
            .encode(self.normal_map_size, &height.normals(self.bump_scale))
    }

    pub fn cube_map(&self) -> CubeMap {
        CubeMap::procedural(self.cube_size)
    }

    /// The matrix that carries normals into cube-map space: M^-T (upper 3x3) or, for the
    /// negative test, M itself.
    pub fn normal_matrix(&self) -> DMat3 {
        let m = DMat3::from_mat4(self.placement.modelview());
        match self.normal_transform {
            NormalTransform::InverseTranspose => m.inverse().transpose(),
            NormalTransform::Modelview => m,
        }
    }

    /// Per-vertex set-up, as in the paper's "Details" slides:
    ///   stage 0: (s, t, 0, 1), the normal-map coordinates;
    ///   stage i = 1..3: (T_i0, T_i1, T_i2, e_i), the rows of the texel matrix T = M^-T S and
    ///   the unnormalized eye vector e = -(eye-space position) (the eye is at the origin).
    /// S = [T B N] as columns; on the quad S = I (an object-space normal map).
    pub fn vertices(&self, mesh: &Mesh) -> Vec<Vertex> {
        let modelview = self.placement.modelview();
        let projection = self
            .camera
            .projection(f64::from(self.width) / f64::from(self.height));
        let normal_matrix = self.normal_matrix();
        mesh.vertices
            .iter()
            .map(|v| {
                let eye = modelview * v.position.extend(1.0);
                let clip = projection * eye;
                let e = -eye.truncate();
                let texel_matrix =
                    normal_matrix * DMat3::from_cols(v.tangent, v.binormal, v.normal);
                let row = |i: usize| texel_matrix.row(i);
                let tc = [
                    [v.uv.x as f32, v.uv.y as f32, 0.0, 1.0],
                    [
                        row(0).x as f32,
                        row(0).y as f32,
                        row(0).z as f32,
                        e.x as f32,
                    ],
                    [
                        row(1).x as f32,
                        row(1).y as f32,
                        row(1).z as f32,
                        e.y as f32,
                    ],
                    [
                        row(2).x as f32,
                        row(2).y as f32,
                        row(2).z as f32,
                        e.z as f32,
                    ],
                ];
                Vertex {
                    clip: clip.as_vec4().to_array(),
                    tc,
                }
            })
            .collect()
    }
}
