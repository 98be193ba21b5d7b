//! Numerical stability on hard inputs: exhaustive and random sweeps of the normal encodings,
//! and named hard cases (tiny, zero and grazing normals, zero and extreme eye vectors, extreme
//! texel-matrix scales, cube edges and corners, a near-singular modelview, a coarse mesh, huge
//! bumps), each run with every formulation of the reflect stage and judged by the per-pixel
//! bounds of `model::bounds` (docs/error-bounds.md).

use anyhow::{Context as _, Result};
use glam::{DMat3, Mat3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::model::bounds::direction_check;
use crate::model::Filter;
use crate::program::{ReflectForm, Technique};
use crate::scene::{BumpScale, Mesh, MeshSpec, Scene, SceneKind, Vertex};
use crate::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use crate::vk::Context;
use crate::{render_with_probes, Prepared};

/// Side of the tiles the sweeps are drawn in: 2^20 texels, one per pixel.
pub const TILE: u32 = 1024;

/// Constant stage inputs of a probe grid: the texel-matrix rows and the eye vector.
#[derive(Clone, Copy, Debug)]
pub struct Inputs {
    pub rows: [[f32; 3]; 3],
    pub eye: [f32; 3],
}

const IDENTITY: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A rotation about (1, 1, 1) by 40 degrees with a non-uniform scale: a texel matrix that is
/// neither orthonormal nor symmetric.
fn skewed_rows() -> [[f32; 3]; 3] {
    let m = Mat3::from_axis_angle(glam::Vec3::ONE.normalize(), 40f32.to_radians())
        * Mat3::from_diagonal(glam::Vec3::new(1.3, 0.7, 1.0));
    [0, 1, 2].map(|i| m.row(i).to_array())
}

/// What one grid draw measured.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct GridStats {
    pub pixels: usize,
    pub non_finite: usize,
    /// Largest angle between the GPU's R and the truth, radians.
    pub max_angle: f64,
    /// Largest observed / allowed angle in the formulation's own precision.
    pub max_ratio: f64,
    /// The same against the fp32 bound (differs from max_ratio only for fp16).
    pub max_ratio_fp32: f64,
    /// Pixels whose bound is unbounded (a divisor interval reaches 0; the guard may fire).
    pub unbounded: usize,
}

impl GridStats {
    fn merge(&mut self, o: GridStats) {
        self.pixels += o.pixels;
        self.non_finite += o.non_finite;
        self.max_angle = self.max_angle.max(o.max_angle);
        self.max_ratio = self.max_ratio.max(o.max_ratio);
        self.max_ratio_fp32 = self.max_ratio_fp32.max(o.max_ratio_fp32);
        self.unbounded += o.unbounded;
    }
}

/// A full-screen quad whose stage-0 coordinates hit one texel centre per pixel (NEAREST), with
/// constant rows and eye vector: the stage inputs are known exactly at every pixel.
fn grid_prepared(
    texels: Texture2d,
    format: NormalFormat,
    form: ReflectForm,
    inputs: Inputs,
) -> Result<Prepared> {
    let (w, h) = (texels.width, texels.height);
    let mut scene = Scene::new(SceneKind::Quad, Technique::Reflect, format, w, h)?;
    scene.filter = Filter::Nearest;
    scene.reflect_form = form;
    scene.cube_size = 16;
    let row = |i: usize| {
        let r = inputs.rows[i];
        [r[0], r[1], r[2], inputs.eye[i]]
    };
    // Clip (-1, -1) is the framebuffer's top-left corner; stage-0 (0, 0) is texel (0, 0).
    let corner = |x: f32, y: f32, s: f32, t: f32| Vertex {
        clip: [x, y, 0.5, 1.0],
        tc: [[s, t, 0.0, 1.0], row(0), row(1), row(2)],
    };
    let vertices = vec![
        corner(-1.0, -1.0, 0.0, 0.0),
        corner(1.0, -1.0, 1.0, 0.0),
        corner(1.0, 1.0, 1.0, 1.0),
        corner(-1.0, 1.0, 0.0, 1.0),
    ];
    // Counter-clockwise in framebuffer space (y down), so front-facing.
    let mesh = Mesh {
        vertices: Vec::new(),
        indices: vec![0, 3, 2, 0, 2, 1],
    };
    Ok(Prepared {
        scene,
        mesh,
        vertices,
        stage0: Some(texels),
        mag: None,
        cube: Some(CubeMap::procedural(16)),
        env: None,
    })
}

/// Draws a grid with probes and checks R at every pixel.
pub fn run_grid(
    ctx: &Context,
    texels: Texture2d,
    format: NormalFormat,
    form: ReflectForm,
    inputs: Inputs,
) -> Result<GridStats> {
    let p = grid_prepared(texels, format, form, inputs)?;
    let frame = render_with_probes(ctx, &p)?;
    let lookup = &frame.probes.as_ref().context("probe draw without probes")?[3];
    let tex = p.stage0.as_ref().expect("grid texture");
    let rows = inputs.rows.map(|r| r.map(f64::from));
    let eye = inputs.eye.map(f64::from);
    let w = tex.width as usize;
    let stats = lookup
        .par_iter()
        .enumerate()
        .fold(GridStats::default, |mut s, (i, r)| {
            let gpu = [r[0], r[1], r[2]].map(f64::from);
            s.pixels += 1;
            if gpu.iter().any(|v| !v.is_finite()) {
                s.non_finite += 1;
                return s;
            }
            let texel = tex.texel((i % w) as u32, (i / w) as u32);
            let (observed, bound) = direction_check(format, texel, rows, eye, form, gpu);
            let (_, bound32) =
                direction_check(format, texel, rows, eye, ReflectForm::Division, gpu);
            let ratio = |b: f64| {
                if observed == 0.0 {
                    0.0
                } else if b == 0.0 {
                    f64::INFINITY
                } else {
                    observed / b
                }
            };
            s.max_angle = s.max_angle.max(observed);
            s.max_ratio = s.max_ratio.max(ratio(bound));
            s.max_ratio_fp32 = s.max_ratio_fp32.max(ratio(bound32));
            s.unbounded += usize::from(bound >= std::f64::consts::PI);
            s
        })
        .reduce(GridStats::default, |mut a, b| {
            a.merge(b);
            a
        });
    Ok(stats)
}

fn texture(width: u32, height: u32, format: TexelFormat, bytes: Vec<u8>) -> Texture2d {
    Texture2d {
        width,
        height,
        format,
        bytes,
    }
}

/// The sweeps: every RGB8 value (2^24, in 16 tiles, for two texel matrices and eyes), every
/// HILO8 value (2^16), and 2^24 random HILO16 values including the rim hi^2 + lo^2 > 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sweep {
    Rgb8Exhaustive,
    Hilo8Exhaustive,
    Hilo16Random,
}

impl Sweep {
    pub const ALL: [Sweep; 3] = [
        Sweep::Rgb8Exhaustive,
        Sweep::Hilo8Exhaustive,
        Sweep::Hilo16Random,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Sweep::Rgb8Exhaustive => "sweep.rgb8.exhaustive",
            Sweep::Hilo8Exhaustive => "sweep.hilo8.exhaustive",
            Sweep::Hilo16Random => "sweep.hilo16.random",
        }
    }

    fn configs() -> [Inputs; 2] {
        [
            Inputs {
                rows: IDENTITY,
                eye: [0.2, 0.3, 1.0],
            },
            Inputs {
                rows: skewed_rows(),
                eye: [-0.5, 0.1, 2.0],
            },
        ]
    }

    pub fn run(self, ctx: &Context) -> Result<GridStats> {
        let mut total = GridStats::default();
        match self {
            Sweep::Rgb8Exhaustive => {
                for inputs in Self::configs() {
                    for tile in 0..16u32 {
                        let bytes = (0..TILE * TILE)
                            .flat_map(|i| {
                                let v = (tile << 20) | i;
                                [
                                    (v & 255) as u8,
                                    ((v >> 8) & 255) as u8,
                                    (v >> 16) as u8,
                                    255,
                                ]
                            })
                            .collect();
                        let tex = texture(TILE, TILE, TexelFormat::Rgba8Unorm, bytes);
                        total.merge(run_grid(
                            ctx,
                            tex,
                            NormalFormat::Rgb8,
                            ReflectForm::Division,
                            inputs,
                        )?);
                    }
                }
            }
            Sweep::Hilo8Exhaustive => {
                for inputs in Self::configs() {
                    let bytes = (0..256u32 * 256)
                        .flat_map(|i| [(i & 255) as u8, (i >> 8) as u8])
                        .collect();
                    let tex = texture(256, 256, TexelFormat::Rg8Snorm, bytes);
                    total.merge(run_grid(
                        ctx,
                        tex,
                        NormalFormat::Hilo8,
                        ReflectForm::Division,
                        inputs,
                    )?);
                }
            }
            Sweep::Hilo16Random => {
                let mut rng = fastrand::Rng::with_seed(16);
                for tile in 0..16 {
                    let bytes = (0..TILE * TILE)
                        .flat_map(|_| rng.u32(..).to_le_bytes())
                        .collect();
                    let tex = texture(TILE, TILE, TexelFormat::Rg16Snorm, bytes);
                    let inputs = Self::configs()[tile % 2];
                    total.merge(run_grid(
                        ctx,
                        tex,
                        NormalFormat::Hilo16,
                        ReflectForm::Division,
                        inputs,
                    )?);
                }
            }
        }
        Ok(total)
    }
}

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

/// The near-singular modelview case, on the CPU: M = R diag(1, 1, 1/c) R' for condition numbers
/// c up to 1e6, M^-T in f32 (glam) against f64, and the largest angle this moves R by over a set
/// of normals and eyes. Returns (condition number, max angle in radians, first-order bound
/// c * 2^-24 * 8) per c.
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
            let mut worst: f64 = 0.0;
            for n in &normals {
                for e in &eyes {
                    let r = |t: DMat3| {
                        let np = t * *n;
                        (2.0 * np * np.dot(*e) / np.dot(np) - *e).normalize()
                    };
                    worst = worst.max(r(exact).angle_between(r(single)));
                }
            }
            (c, worst, c * f64::from(f32::EPSILON) * 8.0)
        })
        .collect()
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
}

pub fn cube_ties(ctx: &Context) -> Result<Vec<TieOutcome>> {
    use crate::model::sample::{candidate_faces, face_coords};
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
        scene.filter = Filter::Nearest;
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
            stage0: None,
            mag: None,
            cube: Some(cube.clone()),
            env: None,
        };
        let frame = crate::render(ctx, &p)?;
        let pixel = &frame.rgba[..4];
        let r = d.map(f64::from);
        let zero = r.iter().all(|c| *c == 0.0);
        // The faces whose NEAREST texel at this direction (clamped to the face) is the pixel.
        let chosen: Vec<usize> = (0..6)
            .filter(|&f| {
                let (_, _, ma) = crate::model::sample::face_components(f, r);
                let st = if ma > 0.0 {
                    face_coords(f, r)
                } else {
                    [0.5, 0.5]
                };
                let t = crate::model::sample::cube_nearest(&cube, f, st.map(|c| c.clamp(0.0, 1.0)));
                (0..4).all(|k| (t[k] * 255.0 - f64::from(pixel[k])).abs() <= 1.0)
            })
            .collect();
        let allowed = if zero {
            (0..6).collect()
        } else {
            candidate_faces(r, crate::model::coordinate_error())
        };
        let accepted = zero || chosen.iter().any(|f| allowed.contains(f));
        out.push(TieOutcome {
            direction: d,
            allowed,
            chosen,
            accepted,
        });
    }
    Ok(out)
}
