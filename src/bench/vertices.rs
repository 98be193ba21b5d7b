//! The per-vertex set-up's cost against vertex count: the torus and the patch at growing
//! tessellation, each drawn with the set-up on the CPU and in the vertex shader, on a frame of
//! fixed size, so the fragment work stays about the same and the vertex work grows.

use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use super::run::sweep_times;
use super::{stats, BenchOptions};
use crate::render::Pass;
use crate::scene::{Mesh, MeshSpec, Scene, SceneKind, Setup};
use crate::vk::Context;
use crate::Prepared;
use model::program::Technique;
use model::texture::NormalFormat;

/// One mesh size drawn with one set-up.
#[derive(Clone, Debug, Serialize)]
pub struct VertexPoint {
    pub mesh: String,
    pub setup: String,
    /// Torus segments per direction, or the patch's grid.
    pub segments: u32,
    pub vertices: u64,
    pub triangles: u64,
    /// Median GPU time of a frame (timestamps).
    pub gpu_ms: f64,
    /// The host's share of a frame whose object moved: the CPU set-up itself (one thread),
    /// or, for the GPU set-up, its uniform block.
    pub cpu_setup_ms: f64,
    /// For the GPU set-up: its GPU time over the CPU set-up's at the same size, with the 95 %
    /// interval of the two set-ups' frames of each round resampled together (compare.rs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub over_cpu_setup: Option<super::compare::Ratio>,
}

/// Where a series turns vertex-bound: the first size whose GPU time is at least twice the
/// smallest mesh's (the fragment-bound plateau).
#[derive(Clone, Debug, Serialize)]
pub struct VertexBound {
    pub mesh: String,
    pub setup: String,
    pub plateau_ms: f64,
    pub from_vertices: Option<u64>,
}

/// A point's series: the mesh and the set-up.
fn same_series(a: &VertexPoint, b: &VertexPoint) -> bool {
    a.mesh == b.mesh && a.setup == b.setup
}

/// The reflect program (HILO16, the bench's main variant) on `kind` at `segments`.
fn scene(o: &BenchOptions, kind: SceneKind, segments: u32, setup: Setup) -> Result<Scene> {
    let (w, h) = o.vertex_frame;
    let mut s = Scene::new(kind, Technique::Reflect, NormalFormat::Hilo16, w, h)?;
    s.setup = setup;
    match &mut s.mesh {
        MeshSpec::Torus { segments: seg, .. } => *seg = [segments, segments],
        MeshSpec::Patch { grid, .. } => *grid = segments,
        _ => unreachable!("the sweep draws the torus and the patch"),
    }
    s.validate()?;
    Ok(s)
}

/// The host time of the set-up a moved object needs before its next frame (the viewer's
/// drag): every vertex for the CPU set-up, the uniform block alone for the GPU set-up (its
/// object-space vertices do not move). The best of three, so a first touch of fresh pages
/// is not counted.
fn host_setup_ms(scene: &Scene, mesh: &Mesh) -> f64 {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            match scene.setup {
                Setup::Cpu => drop(std::hint::black_box(scene.vertices(mesh))),
                Setup::Gpu => drop(std::hint::black_box(scene.setup_block())),
            }
            start.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

/// Every mesh size with both set-ups, timed like the resolution sweep.
pub fn vertex_sweep(
    ctx: &Context,
    o: &BenchOptions,
    tick: &mut impl FnMut(&str),
) -> Result<Vec<VertexPoint>> {
    let mut points = Vec::new();
    let series = [
        (SceneKind::Torus, &o.torus_segments),
        (SceneKind::Patch, &o.patch_grids),
    ];
    for (kind, sizes) in series {
        for &n in sizes {
            let prepared: Vec<Prepared> = [Setup::Cpu, Setup::Gpu]
                .iter()
                .map(|&setup| Prepared::new(&scene(o, kind, n, setup)?))
                .collect::<Result<_>>()?;
            let draws: Vec<(&Prepared, Option<Pass>)> =
                prepared.iter().map(|p| (p, None)).collect();
            // The two set-ups' frames in turn, so that drift hits both alike.
            let times = sweep_times(ctx, o, &draws)?;
            let over_cpu = super::compare::paired_ratio(&times[0], &times[1]);
            for (p, times) in prepared.iter().zip(times) {
                let s = &p.scene;
                points.push(VertexPoint {
                    mesh: kind.name().into(),
                    setup: s.setup.name().into(),
                    segments: n,
                    vertices: p.mesh.vertices.len() as u64,
                    triangles: (p.mesh.indices.len() / 3) as u64,
                    gpu_ms: stats(&times).median,
                    cpu_setup_ms: host_setup_ms(s, &p.mesh),
                    over_cpu_setup: (s.setup == Setup::Gpu).then_some(over_cpu),
                });
                tick(&format!("vertices {} {n} {}", kind.name(), s.setup.name()));
            }
        }
    }
    Ok(points)
}

/// Each series' fragment-bound plateau and where it leaves it.
pub fn vertex_bounds(points: &[VertexPoint]) -> Vec<VertexBound> {
    let mut out: Vec<VertexBound> = Vec::new();
    for p in points {
        if out.iter().any(|b| b.mesh == p.mesh && b.setup == p.setup) {
            continue;
        }
        let series: Vec<&VertexPoint> = points.iter().filter(|q| same_series(p, q)).collect();
        let plateau = series
            .iter()
            .min_by_key(|q| q.vertices)
            .map_or(f64::NAN, |q| q.gpu_ms);
        out.push(VertexBound {
            mesh: p.mesh.clone(),
            setup: p.setup.clone(),
            plateau_ms: plateau,
            from_vertices: series
                .iter()
                .filter(|q| q.gpu_ms >= 2.0 * plateau)
                .map(|q| q.vertices)
                .min(),
        });
    }
    out
}
