//! Scenes as plain data: a mesh with its surface frames, a camera, a modelview, the textures, and
//! the texture-shader program the scene declares. `Scene::vertices` does the per-vertex set-up
//! (the paper's NV_vertex_program work) once, for the GPU and the CPU model alike.

pub mod mesh;

use anyhow::{bail, Result};
use glam::{DMat3, DMat4, DVec3};

use crate::program::Technique;
use crate::texture::{self, CubeMap, HeightField, NormalFormat, Texture2d};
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
    /// The offset_bump_mapping sphere.
    Sphere,
    /// `bumpy_shiny_patch`: an animated bicubic Bezier patch.
    Patch,
}

impl SceneKind {
    pub const ALL: [SceneKind; 4] = [
        SceneKind::Quad,
        SceneKind::Sphere,
        SceneKind::Torus,
        SceneKind::Patch,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Quad => "quad",
            SceneKind::Torus => "torus",
            SceneKind::Sphere => "sphere",
            SceneKind::Patch => "patch",
        }
    }

    /// The techniques that make sense on this scene. The patch is the demo of the true
    /// reflective program, shown beside its per-vertex baseline; its moving, self-overlapping
    /// surface has no single sphere-map orientation for the offset techniques.
    pub fn techniques(self) -> &'static [Technique] {
        match self {
            SceneKind::Quad | SceneKind::Sphere | SceneKind::Torus => &Technique::ALL,
            SceneKind::Patch => &[Technique::PerVertex, Technique::Reflect],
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
    /// The camera's turn about the world y axis. Cube-map space is world space; at 0 it is
    /// also eye space, as in the paper's demos.
    pub yaw_degrees: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 30.0,
            yaw_degrees: 0.0,
        }
    }
}

impl Camera {
    /// World -> eye.
    pub fn view(&self) -> DMat4 {
        DMat4::from_rotation_y(-self.yaw_degrees.to_radians())
    }

    /// Eye -> cube-map (world) space for directions: the texture matrix of per-vertex
    /// reflection mapping, and the left factor of the texel matrix.
    pub fn eye_to_cube(&self) -> DMat3 {
        DMat3::from_mat4(self.view()).transpose()
    }

    /// Vulkan clip space: depth in [0, 1], and y negated so eye-space +y is up in the image
    /// (framebuffer y grows downwards, Vulkan "Coordinate Transformations").
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let p = DMat4::perspective_rh(self.fov_y_degrees.to_radians(), aspect, self.near, self.far);
        DMat4::from_diagonal(glam::DVec4::new(1.0, -1.0, 1.0, 1.0)) * p
    }
}

/// Object placement in world space: translate * rotate_z * rotate_y * rotate_x * scale. A
/// non-uniform scale makes M^-T differ from M; rotate_z turns the object about the view axis,
/// which turns the constant-matrix "dimple" into a "vortical distortion".
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    pub translate: DVec3,
    pub rotate_x_degrees: f64,
    pub rotate_y_degrees: f64,
    pub rotate_z_degrees: f64,
    pub scale: DVec3,
}

impl Placement {
    pub fn model(&self) -> DMat4 {
        DMat4::from_translation(self.translate)
            * DMat4::from_rotation_z(self.rotate_z_degrees.to_radians())
            * DMat4::from_rotation_y(self.rotate_y_degrees.to_radians())
            * DMat4::from_rotation_x(self.rotate_x_degrees.to_radians())
            * DMat4::from_scale(self.scale)
    }
}

/// The constant 2x2 matrix of OFFSET_TEXTURE_2D: A = scale * [cos -sin; sin cos] (the paper's
/// O, "should also include scaling since ds and dt are low precision").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OffsetMatrix {
    pub rotate_degrees: f64,
    pub scale: f64,
}

impl OffsetMatrix {
    /// (a1, a2, a3, a4), column-major as OFFSET_TEXTURE_MATRIX_NV takes them: A = [a1 a3; a2 a4].
    pub fn column_major(&self) -> [f32; 4] {
        let (s, c) = self.rotate_degrees.to_radians().sin_cos();
        let k = self.scale;
        [
            (k * c) as f32,
            (k * s) as f32,
            (-k * s) as f32,
            (k * c) as f32,
        ]
    }
}

/// Bump strength: the paper's "if perturbation is too great, weird results".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BumpScale {
    /// No bumps at all: a control under which every technique reduces to its smooth form.
    Flat,
    Normal,
    Large,
}

impl BumpScale {
    pub fn name(self) -> &'static str {
        match self {
            BumpScale::Flat => "flat",
            BumpScale::Normal => "normal",
            BumpScale::Large => "large",
        }
    }

    pub fn factor(self) -> f64 {
        match self {
            BumpScale::Flat => 0.0,
            BumpScale::Normal => 1.0,
            BumpScale::Large => 4.0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub kind: SceneKind,
    pub technique: Technique,
    pub normal_format: NormalFormat,
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub placement: Placement,
    pub normal_transform: NormalTransform,
    pub bump: BumpScale,
    pub normal_map_size: u32,
    pub cube_size: u32,
    pub env_map_size: u32,
    /// Sphere-map coordinates of the offset techniques: 0.5 + 0.5 env_scale n_eye.xy.
    pub env_scale: f64,
    pub offset_matrix: OffsetMatrix,
    /// OFFSET_TEXTURE_2D_SCALE: RGB *= clamp(mag_bias + mag_scale * mag, 0, 1).
    pub mag_scale: f64,
    pub mag_bias: f64,
    /// The patch's animation time (the SDK demo's tau).
    pub time: f64,
    pub seed: u64,
}

impl Scene {
    /// The built-in scene `kind` drawn with `technique`; errors name the valid techniques.
    pub fn new(
        kind: SceneKind,
        technique: Technique,
        normal_format: NormalFormat,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        if !kind.techniques().contains(&technique) {
            let names: Vec<&str> = kind.techniques().iter().map(|t| t.name()).collect();
            bail!(
                "technique {} does not apply to scene {}; its techniques are: {}",
                technique.name(),
                kind.name(),
                names.join(", ")
            );
        }
        let placement = match kind {
            SceneKind::Quad => Placement {
                translate: DVec3::new(0.0, 0.0, -3.2),
                rotate_x_degrees: -35.0,
                rotate_y_degrees: 25.0,
                rotate_z_degrees: 0.0,
                scale: DVec3::new(1.25, 0.8, 1.0),
            },
            SceneKind::Torus => Placement {
                translate: DVec3::new(0.0, 0.0, -2.2),
                rotate_x_degrees: -55.0,
                rotate_y_degrees: 20.0,
                rotate_z_degrees: 0.0,
                scale: DVec3::new(1.0, 1.0, 1.6),
            },
            SceneKind::Sphere => Placement {
                translate: DVec3::new(0.0, 0.0, -3.4),
                rotate_x_degrees: 20.0,
                rotate_y_degrees: -30.0,
                rotate_z_degrees: 0.0,
                scale: DVec3::new(1.0, 0.9, 1.0),
            },
            SceneKind::Patch => Placement {
                translate: DVec3::new(0.0, 0.0, -6.0),
                rotate_x_degrees: -40.0,
                rotate_y_degrees: 0.0,
                rotate_z_degrees: 20.0,
                scale: DVec3::ONE,
            },
        };
        Ok(Self {
            kind,
            technique,
            normal_format,
            width,
            height,
            camera: Camera::default(),
            placement,
            normal_transform: NormalTransform::InverseTranspose,
            bump: BumpScale::Normal,
            normal_map_size: 256,
            cube_size: 128,
            env_map_size: 256,
            env_scale: 1.0,
            offset_matrix: OffsetMatrix {
                rotate_degrees: 0.0,
                scale: 0.5,
            },
            mag_scale: 1.0,
            mag_bias: 0.25,
            time: 0.6,
            seed: 7,
        })
    }

    /// The true reflective program on `kind` (the foundation's scenes).
    pub fn preset(kind: SceneKind, normal_format: NormalFormat, width: u32, height: u32) -> Self {
        Self::new(kind, Technique::Reflect, normal_format, width, height)
            .expect("every scene supports the reflect technique")
    }

    /// quad.reflect.rgb8, torus.offset, ...: the normal format only where the technique has one.
    pub fn name(&self) -> String {
        let mut name = format!("{}.{}", self.kind.name(), self.technique.name());
        if self.technique.uses_normal_format() {
            name = format!("{name}.{}", self.normal_format.name());
        }
        if self.bump != BumpScale::Normal {
            name = format!("{name}.{}-bumps", self.bump.name());
        }
        name
    }

    pub fn mesh(&self) -> Mesh {
        match self.kind {
            SceneKind::Quad => Mesh::quad(2.0),
            SceneKind::Torus => Mesh::torus(0.5, 0.25, 40, 40),
            SceneKind::Sphere => Mesh::sphere(30, 60),
            SceneKind::Patch => Mesh::bezier_patch(self.time, 24),
        }
    }

    /// The patch is seen from both sides as it moves; the closed meshes cull back faces.
    pub fn cull_back_faces(&self) -> bool {
        self.kind != SceneKind::Patch
    }

    pub fn height_field(&self) -> HeightField {
        HeightField::procedural(self.normal_map_size, self.seed)
    }

    pub fn normal_map(&self) -> Texture2d {
        self.normal_format.encode(
            self.normal_map_size,
            &self.height_field().normals(self.bump.factor()),
        )
    }

    /// Stage 0 of the offset techniques: DSDT (ds, dt).
    pub fn dsdt_map(&self) -> Texture2d {
        texture::dsdt_map(
            self.normal_map_size,
            &self.height_field().normals(self.bump.factor()),
        )
    }

    /// Stage 0 of DOT_PRODUCT_TEXTURE_2D: (ds, dt, 1).
    pub fn dsdt_one_map(&self) -> Texture2d {
        texture::dsdt_one_map(
            self.normal_map_size,
            &self.height_field().normals(self.bump.factor()),
        )
    }

    pub fn mag_map(&self) -> Texture2d {
        texture::mag_map(&self.height_field())
    }

    pub fn cube_map(&self) -> CubeMap {
        CubeMap::procedural(self.cube_size)
    }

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
                        let e = to_cube * -eye.truncate();
                        let texel_matrix = to_cube
                            * normal_matrix
                            * DMat3::from_cols(v.tangent, v.binormal, v.normal);
                        let row = |i: usize| {
                            let r = texel_matrix.row(i);
                            [r.x as f32, r.y as f32, r.z as f32, e[i] as f32]
                        };
                        [st, row(0), row(1), row(2)]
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
