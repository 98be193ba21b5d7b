//! The named hard cases: tiny, zero and grazing normals, zero and extreme eyes, extreme
//! texel-matrix scales, a coarse torus, huge bumps.

use serde::{Deserialize, Serialize};

use super::{skewed_rows, texture, Inputs, IDENTITY};
use crate::scene::{BumpScale, MeshSpec, Scene, SceneKind};
use model::program::ReflectForm;
use model::texture::{NormalFormat, TexelFormat, Texture2d};

/// The named hard cases.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Hard {
    /// Decoded normals near zero: RGB8 components of 127 and 128 (2c - 1 = -1/255 or +1/255).
    TinyNormal,
    /// N' = 0 exactly (a zero texel matrix): the guard gives R = -E.
    ZeroNormal,
    /// E = 0 exactly (a vertex at the eye): R = 0, the guard gives (0, 0, -1).
    ZeroEye,
    /// Normals over the whole sphere against a fixed eye: N'.E from 1 through 0 to -1.
    Grazing,
    /// |E| scaled by 10^k: R is homogeneous of degree 1 in E.
    EyeScale(i32),
    /// The texel matrix scaled by 10^k: R is homogeneous of degree 0 in N'.
    MatrixScale(i32),
    /// The torus at 4 x 4 segments: a strongly skewed interpolated texel matrix.
    CoarseTorus,
    /// Bump scale x16: normals nearly in the tangent plane.
    HugeBumps,
}

impl Hard {
    pub const ALL: [Hard; 14] = [
        Hard::TinyNormal,
        Hard::ZeroNormal,
        Hard::ZeroEye,
        Hard::Grazing,
        Hard::EyeScale(-6),
        Hard::EyeScale(-3),
        Hard::EyeScale(3),
        Hard::EyeScale(6),
        Hard::MatrixScale(-3),
        Hard::MatrixScale(3),
        Hard::MatrixScale(6),
        Hard::MatrixScale(-6),
        Hard::CoarseTorus,
        Hard::HugeBumps,
    ];

    pub fn name(self) -> String {
        match self {
            Hard::TinyNormal => "tiny-normal".into(),
            Hard::ZeroNormal => "zero-normal".into(),
            Hard::ZeroEye => "zero-eye".into(),
            Hard::Grazing => "grazing".into(),
            Hard::EyeScale(k) => format!("eye-scale-1e{k}"),
            Hard::MatrixScale(k) => format!("matrix-scale-1e{k}"),
            Hard::CoarseTorus => "coarse-torus".into(),
            Hard::HugeBumps => "huge-bumps".into(),
        }
    }

    /// The scene of the mesh-based cases.
    pub fn scene(self, form: ReflectForm) -> Option<Scene> {
        let mut scene = match self {
            Hard::CoarseTorus => {
                let mut s = Scene::preset(SceneKind::Torus, NormalFormat::Hilo16, 256, 256);
                s.mesh = MeshSpec::Torus {
                    core_radius: 0.5,
                    tube_radius: 0.25,
                    segments: [4, 4],
                };
                s
            }
            Hard::HugeBumps => {
                let mut s = Scene::preset(SceneKind::Torus, NormalFormat::Hilo16, 256, 256);
                s.bump = BumpScale::Huge;
                s
            }
            _ => return None,
        };
        scene.reflect_form = form;
        Some(scene)
    }

    /// The probe grids of the synthetic cases: (texels, format, inputs) per tile.
    pub fn grids(self) -> Vec<(Texture2d, NormalFormat, Inputs)> {
        let n = 256u32;
        let rgb8 = |f: &dyn Fn(u32, u32) -> [u8; 3]| {
            let bytes = (0..n * n).flat_map(|i| {
                let c = f(i % n, i / n);
                [c[0], c[1], c[2], 255]
            });
            texture(n, n, TexelFormat::Rgba8Unorm, bytes.collect())
        };
        // Hemisphere normals (z > 0) on a grid, as RGB8.
        let hemisphere = || {
            rgb8(&|x, y| {
                let (a, b) = (
                    x as f64 / n as f64 * 2.0 - 1.0,
                    y as f64 / n as f64 * 2.0 - 1.0,
                );
                let v = glam::DVec3::new(a * 0.9, b * 0.9, 1.0).normalize();
                [v.x, v.y, v.z].map(|c| ((c + 1.0) * 127.5).round() as u8)
            })
        };
        let eye = [0.3, 0.2, 1.0];
        let scaled = |k: i32, v: [f32; 3]| v.map(|c| c * 10f32.powi(k));
        match self {
            Hard::TinyNormal => {
                let tiny = rgb8(&|x, y| {
                    let i = (x + 3 * y) % 8;
                    [
                        127 + (i & 1) as u8,
                        127 + ((i >> 1) & 1) as u8,
                        127 + ((i >> 2) & 1) as u8,
                    ]
                });
                [[0.2, 0.3, 1.0], [-1.0, 0.5, 0.2], [0.0, 0.0, 1.0]]
                    .into_iter()
                    .map(|e| {
                        (
                            tiny.clone(),
                            NormalFormat::Rgb8,
                            Inputs {
                                rows: skewed_rows(),
                                eye: e,
                            },
                        )
                    })
                    .collect()
            }
            Hard::ZeroNormal => vec![(
                hemisphere(),
                NormalFormat::Rgb8,
                Inputs {
                    rows: [[0.0; 3]; 3],
                    eye,
                },
            )],
            Hard::ZeroEye => vec![(
                hemisphere(),
                NormalFormat::Rgb8,
                Inputs {
                    rows: IDENTITY,
                    eye: [0.0; 3],
                },
            )],
            Hard::Grazing => {
                // Normals over the sphere: theta across, phi down; E = +z, so N.E = cos(theta).
                let sphere = rgb8(&|x, y| {
                    let theta = (x as f64 + 0.5) / n as f64 * std::f64::consts::PI;
                    let phi = (y as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
                    let v = [
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ];
                    v.map(|c| ((c + 1.0) * 127.5).round() as u8)
                });
                vec![(
                    sphere,
                    NormalFormat::Rgb8,
                    Inputs {
                        rows: IDENTITY,
                        eye: [0.0, 0.0, 1.0],
                    },
                )]
            }
            Hard::EyeScale(k) => vec![(
                hemisphere(),
                NormalFormat::Rgb8,
                Inputs {
                    rows: skewed_rows(),
                    eye: scaled(k, eye),
                },
            )],
            Hard::MatrixScale(k) => {
                let rows = skewed_rows().map(|r| scaled(k, r));
                vec![(hemisphere(), NormalFormat::Rgb8, Inputs { rows, eye })]
            }
            Hard::CoarseTorus | Hard::HugeBumps => Vec::new(),
        }
    }
}
