//! What the GPU set-up (`setup = "gpu"`, glsl/setup.vert) reads: the mesh's object-space
//! vertices and one uniform block with the draw's matrices, each rounded once to f32. The
//! vertex program computes from these what `Scene::vertices` computes on the CPU; the model's
//! interval form of the same program is crates/texture-shader-model/src/vertex.rs.

use glam::{DMat3, DMat4};
use model::{ObjectVertex, SetupBlock};

use super::{Mesh, MeshSpec, Scene, SceneKind};

/// Where the per-vertex set-up runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Setup {
    /// Once on the CPU (src/scene/setup.rs); the vertex shader passes the coordinates through.
    #[default]
    Cpu,
    /// In the vertex shader (glsl/setup.vert), from object-space data and the matrices.
    Gpu,
}

model::named!(Setup, "set-up", "set-ups", {
    Cpu => "cpu",
    Gpu => "gpu",
});

impl Setup {
    pub fn is_cpu(&self) -> bool {
        *self == Setup::Cpu
    }
}

fn mat4_columns(m: DMat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d().map(|c| c.map(|v| v as f32))
}

fn mat3_columns(m: DMat3) -> [[f32; 4]; 3] {
    m.to_cols_array_2d()
        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0])
}

impl Scene {
    /// Whether the set-up evaluates the patch on the GPU.
    pub fn setup_is_patch(&self) -> bool {
        self.kind() == SceneKind::Patch
    }

    /// The draw's uniform block for the GPU set-up.
    pub fn setup_block(&self) -> SetupBlock {
        let aspect = f64::from(self.width) / f64::from(self.height);
        let mut control = [[0.0f32; 4]; 16];
        if let MeshSpec::Patch { time, .. } = self.mesh {
            let points = super::mesh::patch_control_points(time);
            for (k, c) in control.iter_mut().enumerate() {
                let p = points[k / 4][k % 4];
                *c = [p.x as f32, p.y as f32, p.z as f32, 1.0];
            }
        }
        SetupBlock {
            modelview: mat4_columns(self.modelview()),
            projection: mat4_columns(self.camera.projection(aspect)),
            normal_matrix: mat3_columns(self.normal_matrix()),
            to_cube: mat3_columns(self.camera.eye_to_cube()),
            env: [(0.5 * self.env_scale) as f32, 0.0, 0.0, 0.0],
            control,
        }
    }

    /// The mesh's vertices as the GPU set-up reads them.
    pub fn object_vertices(&self, mesh: &Mesh) -> Vec<ObjectVertex> {
        let patch = self.setup_is_patch();
        let v4 = |v: glam::DVec3, w: f32| [v.x as f32, v.y as f32, v.z as f32, w];
        mesh.vertices
            .iter()
            .map(|v| {
                let st = [v.uv.x as f32, v.uv.y as f32, 0.0, 1.0];
                if patch {
                    // The patch's (s, t) is 2 (u, v) (src/scene/mesh.rs): halving is exact.
                    let uv = [(v.uv.x / 2.0) as f32, (v.uv.y / 2.0) as f32, 0.0, 1.0];
                    return ObjectVertex {
                        position: uv,
                        st,
                        ..Default::default()
                    };
                }
                ObjectVertex {
                    position: v4(v.position, 1.0),
                    st,
                    tangent: v4(v.tangent, 0.0),
                    binormal: v4(v.binormal, 0.0),
                    normal: v4(v.normal, 0.0),
                }
            })
            .collect()
    }
}
