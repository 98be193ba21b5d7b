//! Scenes as plain data: a mesh with its surface frames, a camera, a modelview, the textures, and
//! the texture-shader program the scene declares. `Scene::vertices` does the per-vertex set-up
//! (the paper's NV_vertex_program work) once, for the GPU and the CPU model alike.

mod expect;
pub mod explicit;
pub mod file;
mod gpu_setup;
pub mod inline;
pub mod mesh;
pub mod pngs;
mod sampling;
mod setup;
mod sources;

use anyhow::{bail, Result};
use glam::{DMat3, DMat4, DVec3};
use serde::{Deserialize, Serialize};

pub use expect::{ExpectOutcome, Expectation};
pub use gpu_setup::Setup;
pub use mesh::{Mesh, MeshVertex};
use model::program::{LodMode, ReflectForm, Technique};
use model::texture::NormalFormat;
use model::TextureFilter;
pub use sampling::{CubeSampling, Sampling, StageSampling};
pub use setup::reflect_coordinates;
pub use sources::TextureSources;

/// Which matrix carries normals into cube-map (eye) space. Only `InverseTranspose` is right
/// (the paper: "the upper 3x3 of the inverse transpose of the MODELVIEW matrix");
/// `Modelview` is the classic mistake, kept so a negative test can show the comparator failing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalTransform {
    InverseTranspose,
    Modelview,
}

model::named!(NormalTransform, "normal transform", "normal transforms", {
    InverseTranspose => "inverse-transpose",
    Modelview => "modelview",
});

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
    /// A scene file's own clip-space vertices and stage coordinates (`[mesh] kind =
    /// "vertices"`); not a built-in case.
    Vertices,
}

model::named!(SceneKind, "scene", "scenes", {
    Quad => "quad",
    Sphere => "sphere",
    Torus => "torus",
    Patch => "patch",
    Vertices => "vertices",
});

impl SceneKind {
    /// The paper's meshes: the built-in cases, the gallery and the viewer's scenes.
    pub const BUILT_IN: [SceneKind; 4] = [
        SceneKind::Quad,
        SceneKind::Sphere,
        SceneKind::Torus,
        SceneKind::Patch,
    ];

    /// The techniques that make sense on this scene. The patch is the demo of the true
    /// reflective program, shown beside its per-vertex baseline; its moving, self-overlapping
    /// surface has no single sphere-map orientation for the offset techniques.
    pub fn techniques(self) -> &'static [Technique] {
        match self {
            SceneKind::Quad | SceneKind::Sphere | SceneKind::Torus | SceneKind::Vertices => {
                Technique::NAMED
            }
            SceneKind::Patch => &[Technique::PerVertex, Technique::Reflect],
        }
    }
}

/// The camera: a perspective projection looking down -z from the eye-space origin.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OffsetMatrix {
    pub rotate_degrees: f64,
    pub scale: f64,
    /// The four entries themselves, (a1, a2, a3, a4) in OFFSET_TEXTURE_MATRIX_NV order, in
    /// place of `rotate_degrees` and `scale`: a ported test's own matrix (docs/scene-files.md
    /// maps D3D's BUMPENVMAT00..11 onto it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[f64; 4]>,
}

impl OffsetMatrix {
    /// scale R(angle), the paper's form.
    pub fn rotation(rotate_degrees: f64, scale: f64) -> Self {
        Self {
            rotate_degrees,
            scale,
            matrix: None,
        }
    }

    /// (a1, a2, a3, a4), column-major as OFFSET_TEXTURE_MATRIX_NV takes them: A = [a1 a3; a2 a4].
    pub fn column_major(&self) -> [f32; 4] {
        if let Some(m) = self.matrix {
            return m.map(|v| v as f32);
        }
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
    /// x16: normals nearly in the tangent plane (a hard case of the stability suite).
    Huge,
}

model::named!(BumpScale, "bump scale", "bump scales", {
    Flat => "flat",
    Normal => "normal",
    Large => "large",
    Huge => "huge",
});

impl BumpScale {
    pub fn factor(self) -> f64 {
        match self {
            BumpScale::Flat => 0.0,
            BumpScale::Normal => 1.0,
            BumpScale::Large => 4.0,
            BumpScale::Huge => 16.0,
        }
    }
}

/// The mesh and its parameters (a scene file's `[mesh]` table, tagged by `kind`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MeshSpec {
    Quad {
        side: f64,
    },
    Sphere {
        stacks: u32,
        slices: u32,
    },
    Torus {
        core_radius: f64,
        tube_radius: f64,
        segments: [u32; 2],
    },
    /// `time` is the SDK demo's tau, which animates the four inner control points.
    Patch {
        time: f64,
        grid: u32,
    },
    /// A ported test's own vertices (src/scene/explicit.rs).
    Vertices(Box<explicit::ExplicitVertices>),
}

impl MeshSpec {
    /// The meshes of the paper's demos (see `Mesh`).
    pub fn preset(kind: SceneKind) -> Self {
        match kind {
            SceneKind::Quad => MeshSpec::Quad { side: 2.0 },
            SceneKind::Sphere => MeshSpec::Sphere {
                stacks: 30,
                slices: 60,
            },
            SceneKind::Torus => MeshSpec::Torus {
                core_radius: 0.5,
                tube_radius: 0.25,
                segments: [40, 40],
            },
            SceneKind::Patch => MeshSpec::Patch {
                time: 0.6,
                grid: 24,
            },
            SceneKind::Vertices => MeshSpec::Vertices(Box::default()),
        }
    }

    pub fn kind(&self) -> SceneKind {
        match self {
            MeshSpec::Quad { .. } => SceneKind::Quad,
            MeshSpec::Sphere { .. } => SceneKind::Sphere,
            MeshSpec::Torus { .. } => SceneKind::Torus,
            MeshSpec::Patch { .. } => SceneKind::Patch,
            MeshSpec::Vertices(_) => SceneKind::Vertices,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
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
    pub seed: u64,
    /// Within a level and, with `mipmaps`, between levels (`TextureFilter`).
    pub filter: TextureFilter,
    /// Whether every stage texture carries its mip chain (`model::texture::mip`) down to 1 x 1,
    /// sampled with implicit LOD.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub mipmaps: bool,
    /// How the dependent lookups take their LOD: the quad's differences of their coordinates
    /// (`implicit`) or the chain rule from the interpolated inputs (`gradients`).
    #[serde(default, skip_serializing_if = "LodMode::is_implicit")]
    pub lod: LodMode,
    /// How the reflect stage computes R (reflect technique only).
    #[serde(default)]
    pub reflect_form: ReflectForm,
    /// The offset stage as OFFSET_PROJECTIVE_TEXTURE_2D(_SCALE)_NV: (s1/q1, t1/q1) + A (ds, dt).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub projective_offset: bool,
    /// Where the per-vertex set-up runs: the CPU (`Scene::vertices`) or the vertex shader.
    #[serde(default, skip_serializing_if = "Setup::is_cpu")]
    pub setup: Setup,
    pub mesh: MeshSpec,
    #[serde(default, skip_serializing_if = "textures_are_procedural")]
    pub textures: TextureSources,
    #[serde(default, skip_serializing_if = "Sampling::is_default")]
    pub sampling: Sampling,
    /// A ported test's own expected colours (`[[expect]]`), checked by `conform --scene`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub expect: Vec<Expectation>,
}

fn textures_are_procedural(t: &TextureSources) -> bool {
    *t == TextureSources::default()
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
            // Explicit vertices bypass the set-up, so the placement is unused.
            SceneKind::Vertices => Placement {
                translate: DVec3::new(0.0, 0.0, -3.0),
                rotate_x_degrees: 0.0,
                rotate_y_degrees: 0.0,
                rotate_z_degrees: 0.0,
                scale: DVec3::ONE,
            },
        };
        Ok(Self {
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
            offset_matrix: OffsetMatrix::rotation(0.0, 0.5),
            mag_scale: 1.0,
            mag_bias: 0.25,
            seed: 7,
            filter: TextureFilter::Linear,
            mipmaps: false,
            lod: LodMode::Implicit,
            reflect_form: ReflectForm::Division,
            projective_offset: false,
            setup: Setup::Cpu,
            mesh: MeshSpec::preset(kind),
            textures: TextureSources::default(),
            expect: Vec::new(),
            sampling: Sampling::default(),
        })
    }

    /// The true reflective program on `kind` (the foundation's scenes).
    pub fn preset(kind: SceneKind, normal_format: NormalFormat, width: u32, height: u32) -> Self {
        Self::new(kind, Technique::Reflect, normal_format, width, height)
            .expect("every scene supports the reflect technique")
    }

    pub fn kind(&self) -> SceneKind {
        self.mesh.kind()
    }

    pub fn mesh(&self) -> Mesh {
        match &self.mesh {
            MeshSpec::Quad { side } => Mesh::quad(*side),
            MeshSpec::Torus {
                core_radius,
                tube_radius,
                segments,
            } => Mesh::torus(*core_radius, *tube_radius, segments[0], segments[1]),
            MeshSpec::Sphere { stacks, slices } => Mesh::sphere(*stacks, *slices),
            MeshSpec::Patch { time, grid } => Mesh::bezier_patch(*time, *grid),
            // The set-up is bypassed: the mesh carries only the triangles.
            MeshSpec::Vertices(v) => Mesh {
                vertices: Vec::new(),
                indices: v.indices(),
            },
        }
    }

    /// The patch is seen from both sides as it moves; the closed meshes cull back faces.
    pub fn cull_back_faces(&self) -> bool {
        !matches!(self.kind(), SceneKind::Patch | SceneKind::Vertices)
    }
}
