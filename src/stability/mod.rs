//! Numerical stability on hard inputs: exhaustive and random sweeps of the normal encodings,
//! and named hard cases (tiny, zero and grazing normals, zero and extreme eye vectors, extreme
//! texel-matrix scales, cube edges and corners, a near-singular modelview, a coarse mesh, huge
//! bumps), each run with every formulation of the reflect stage and judged by the per-pixel
//! bounds of `model::bounds` (docs/error-bounds.md).

use anyhow::Result;
use glam::Mat3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::scene::{Mesh, Scene, SceneKind};
use crate::vk::Context;
use crate::{render_probe, Prepared};
pub use model::bounds::Conversion;
use model::direction::{DirectionCheck, LANES};
use model::program::{ReflectForm, Technique};
use model::texture::{CubeMap, NormalFormat, TexelFormat, Texture2d};
use model::Filter;
use model::Vertex;

mod edges;
mod hard;
mod sweep;

pub use edges::{cube_ties, near_singular_modelview, TieOutcome, TIE_DIRECTIONS};
pub use hard::Hard;
pub use sweep::Sweep;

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

/// The pixel with the largest observed / allowed angle, with every input that decides it: what
/// a driver engineer needs to reproduce the case on a few values (`OUT/<case>/worst.json`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct WorstPixel {
    /// Observed / allowed at this pixel.
    pub ratio: f64,
    /// The pixel, which is also the texel (one texel centre per pixel, NEAREST).
    pub pixel: [u32; 2],
    /// The texel's format (`NormalFormat`, e.g. Rgb8) and its bytes as stored.
    pub format: String,
    pub texel_bytes: Vec<u8>,
    /// The texel decoded exactly ("Fixed-Point Data Conversions"), before EXPAND_NORMAL.
    pub texel: [f64; 4],
    /// The constant texel-matrix rows and eye vector of the grid.
    pub rows: [[f64; 3]; 3],
    pub eye: [f64; 3],
    /// R in f64 from the exact inputs (the division form), and what the GPU's lookup probe held.
    pub truth: [f64; 3],
    pub gpu: [f64; 3],
    /// The angle between the two and the angle the bound allows there, radians.
    pub observed_rad: f64,
    pub allowed_rad: f64,
}

/// What one grid draw measured.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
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
    /// Where `max_ratio` was measured (none when every angle is 0).
    pub worst: Option<WorstPixel>,
}

impl GridStats {
    /// Both grids' figures together, the worst pixel of the two kept.
    pub fn merge(&mut self, o: GridStats) {
        if o.worst.as_ref().map(|w| w.ratio) > self.worst.as_ref().map(|w| w.ratio) {
            self.worst = o.worst;
        }
        self.pixels += o.pixels;
        self.non_finite += o.non_finite;
        self.max_angle = self.max_angle.max(o.max_angle);
        self.max_ratio = self.max_ratio.max(o.max_ratio);
        self.max_ratio_fp32 = self.max_ratio_fp32.max(o.max_ratio_fp32);
        self.unbounded += o.unbounded;
    }

    /// One pixel: the GPU's R, its (observed, allowed) angles, and the fp32 bound; its ratio
    /// (infinite for NaN or Inf), for the caller to keep the worst pixel.
    fn add(&mut self, gpu: [f64; 3], (observed, bound): (f64, f64), bound32: f64) -> f64 {
        self.pixels += 1;
        if gpu.iter().any(|v| !v.is_finite()) {
            self.non_finite += 1;
            return f64::INFINITY;
        }
        let ratio = |b: f64| {
            if observed == 0.0 {
                0.0
            } else if b == 0.0 {
                f64::INFINITY
            } else {
                observed / b
            }
        };
        self.max_angle = self.max_angle.max(observed);
        self.max_ratio = self.max_ratio.max(ratio(bound));
        self.max_ratio_fp32 = self.max_ratio_fp32.max(ratio(bound32));
        self.unbounded += usize::from(bound >= std::f64::consts::PI);
        ratio(bound)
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
    scene.filter = Filter::Nearest.into();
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
        object_vertices: Vec::new(),
        setup_block: None,
        stage0: Some(texels),
        mag: None,
        cube: Some(CubeMap::procedural(16)),
        env: None,
        chains: Default::default(),
    })
}

/// Draws a grid with probes and checks R at every pixel, taking the texels' conversion as
/// `conversion` says.
pub fn run_grid(
    ctx: &Context,
    texels: Texture2d,
    format: NormalFormat,
    form: ReflectForm,
    inputs: Inputs,
    conversion: Conversion,
) -> Result<GridStats> {
    Ok(draw_grid(ctx, texels, format, form, inputs)?.check(conversion))
}

/// A grid drawn and read back, with what its check needs.
struct DrawnGrid {
    prepared: Prepared,
    /// The lookup probe: R at every pixel.
    lookup: Vec<[f32; 4]>,
    format: NormalFormat,
    form: ReflectForm,
    inputs: Inputs,
}

fn draw_grid(
    ctx: &Context,
    texels: Texture2d,
    format: NormalFormat,
    form: ReflectForm,
    inputs: Inputs,
) -> Result<DrawnGrid> {
    let prepared = grid_prepared(texels, format, form, inputs)?;
    let lookup = render_probe(ctx, &prepared, crate::render::Probe::Lookup)?;
    Ok(DrawnGrid {
        prepared,
        lookup,
        format,
        form,
        inputs,
    })
}

/// Draws the grids one after another while the ones already drawn are checked: the draw is
/// mostly one thread (set-up, the copies of the read-back, the first touch of new memory) and
/// the check is spread over every core, so a sweep takes about the longer of the two, not
/// their sum. At most two grids wait to be checked, which bounds the memory held.
fn run_grids(
    ctx: &Context,
    grids: impl Iterator<Item = (Texture2d, NormalFormat, Inputs)>,
    conversion: Conversion,
) -> Result<GridStats> {
    let (drawn, to_check) = std::sync::mpsc::sync_channel::<DrawnGrid>(1);
    std::thread::scope(|scope| {
        let checker = scope.spawn(move || {
            let mut total = GridStats::default();
            for grid in to_check {
                total.merge(grid.check(conversion));
            }
            total
        });
        for (texels, format, inputs) in grids {
            let grid = draw_grid(ctx, texels, format, ReflectForm::Division, inputs)?;
            if drawn.send(grid).is_err() {
                // The checker has panicked, which its join reports.
                break;
            }
        }
        drop(drawn);
        checker
            .join()
            .map_err(|_| anyhow::anyhow!("the grid checker panicked"))
    })
}

impl DrawnGrid {
    fn check(&self, conversion: Conversion) -> GridStats {
        let (format, form) = (self.format, self.form);
        let tex = self.prepared.stage0.as_ref().expect("grid texture");
        let rows = self.inputs.rows.map(|r| r.map(f64::from));
        let eye = self.inputs.eye.map(f64::from);
        let w = tex.width as usize;
        let check = DirectionCheck::new(format, rows, eye, conversion);
        // LANES pixels a step (`DirectionCheck::check_lanes`); a last, shorter chunk repeats
        // its last pixel in the spare lanes and counts none of them.
        self.lookup
            .par_chunks(LANES)
            .enumerate()
            .fold(GridStats::default, |mut s, (c, chunk)| {
                let pixel = |l: usize| l.min(chunk.len() - 1);
                let gpu: [[f64; 3]; LANES] =
                    std::array::from_fn(|l| [0, 1, 2].map(|k| f64::from(chunk[pixel(l)][k])));
                let texels = std::array::from_fn(|l| {
                    let i = c * LANES + pixel(l);
                    tex.texel((i % w) as u32, (i / w) as u32)
                });
                let checked = check.check_lanes(&texels, form, &gpu);
                // The fp32 division form's bound, which the other formulations are also held
                // to; the same check when the grid is drawn in that form.
                let checked32 = if form == ReflectForm::Division {
                    checked
                } else {
                    check.check_lanes(&texels, ReflectForm::Division, &gpu)
                };
                for l in 0..chunk.len() {
                    let ratio = s.add(gpu[l], checked[l], checked32[l].1);
                    if ratio > s.worst.as_ref().map_or(0.0, |w| w.ratio) {
                        let i = c * LANES + l;
                        s.worst = Some(self.worst_pixel(i, gpu[l], checked[l], ratio, &check));
                    }
                }
                s
            })
            .reduce(GridStats::default, |mut a, b| {
                a.merge(b);
                a
            })
    }

    /// The pixel at index `i`, described for its reproducer.
    fn worst_pixel(
        &self,
        i: usize,
        gpu: [f64; 3],
        checked: (f64, f64),
        ratio: f64,
        check: &DirectionCheck,
    ) -> WorstPixel {
        let tex = self.prepared.stage0.as_ref().expect("grid texture");
        let w = tex.width as usize;
        let (x, y) = ((i % w) as u32, (i / w) as u32);
        let n = tex.format.bytes_per_texel();
        let rows = self.inputs.rows.map(|r| r.map(f64::from));
        let eye = self.inputs.eye.map(f64::from);
        let texel = tex.texel(x, y);
        WorstPixel {
            ratio,
            pixel: [x, y],
            format: format!("{:?}", self.format),
            texel_bytes: tex.bytes[i * n..(i + 1) * n].to_vec(),
            texel,
            rows,
            eye,
            truth: check.truth_at(texel),
            gpu,
            observed_rad: checked.0,
            allowed_rad: checked.1,
        }
    }
}

fn texture(width: u32, height: u32, format: TexelFormat, bytes: Vec<u8>) -> Texture2d {
    Texture2d {
        width,
        height,
        format,
        bytes,
    }
}
