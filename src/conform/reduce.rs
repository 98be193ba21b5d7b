//! `conform --reduce`: a failing scene case shrinks to the smallest scene that still fails at
//! the same stage, as a driver team wants it in a bug report. The scene becomes explicit
//! clip-space vertices (the stage inputs the set-up computed, bit for bit), is cropped to a
//! few pixels around a failing pixel by an affine change of clip space (which keeps every
//! pixel's interpolated inputs), loses every triangle it can, and shrinks its procedural
//! textures while the failure stays; each step is kept only if the case still fails at the
//! same stage. A failure of the GPU set-up's vertex program keeps its mesh and set-up and
//! shrinks them instead.

use anyhow::Result;

use super::{run_case, Case, CaseKind, CaseResult, Status};
use crate::scene::explicit::ExplicitVertices;
use crate::scene::{MeshSpec, Scene};
use crate::vk::Context;
use crate::Prepared;

/// The crops tried, largest first; the issue asks for at most 16 x 16.
const CROP_SIDES: [u32; 4] = [16, 8, 4, 2];

/// The smallest scene found, and what it took.
pub struct Reduced {
    pub scene: Scene,
    pub stage: String,
    /// Cases run while reducing.
    pub runs: usize,
}

impl Reduced {
    pub fn triangles(&self) -> usize {
        match &self.scene.mesh {
            MeshSpec::Vertices(v) => v.indices().len() / 3,
            _ => 0,
        }
    }
}

/// Reduces a failing scene case; `None` when the case is no scene, did not fail at a stage,
/// or its explicit form no longer fails (a failure that needs back-face culling).
pub fn reduce(ctx: &Context, case: &Case, failed: &CaseResult) -> Result<Option<Reduced>> {
    let Some(scene) = case.scene() else {
        return Ok(None);
    };
    if failed.status != Status::Fail || failed.failing_stage.is_empty() {
        return Ok(None);
    }
    let mut r = Reducer {
        ctx,
        stage: failed.failing_stage.clone(),
        runs: 0,
    };
    if r.stage == model::vertex::VERTEX_STAGE {
        // The GPU set-up's own failure needs its mesh and set-up, not explicit vertices.
        let best = r.coarsest_mesh(scene.into_owned());
        let best = r.smaller_textures(best);
        return Ok(Some(Reduced {
            scene: best,
            stage: r.stage,
            runs: r.runs,
        }));
    }
    let explicit = as_explicit(&scene)?;
    if !r.still_fails(&explicit) {
        return Ok(None);
    }
    let at = failed
        .first_failure
        .unwrap_or((scene.width / 2, scene.height / 2));
    let (mut best, at) = r.crop(explicit, at);
    best = r.fewest_triangles(best, at);
    best = r.smaller_textures(best);
    Ok(Some(Reduced {
        scene: best,
        stage: r.stage,
        runs: r.runs,
    }))
}

struct Reducer<'a> {
    ctx: &'a Context,
    stage: String,
    runs: usize,
}

impl Reducer<'_> {
    /// Whether `scene` fails at the reduced case's stage (a scene the steps made invalid does
    /// not: it reports another status).
    fn still_fails(&mut self, scene: &Scene) -> bool {
        self.runs += 1;
        let case = Case {
            name: "reduce".into(),
            kind: CaseKind::Scene(Box::new(scene.clone())),
        };
        let r = run_case(self.ctx, &case, None, "");
        r.status == Status::Fail && r.failing_stage == self.stage
    }

    /// The smallest window around `at` that still fails, and `at` inside it.
    fn crop(&mut self, scene: Scene, at: (u32, u32)) -> (Scene, (u32, u32)) {
        let mut best = (scene.clone(), at);
        for side in CROP_SIDES {
            let w = side.min(scene.width);
            let h = side.min(scene.height);
            let x0 = at.0.saturating_sub(w / 2).min(scene.width - w);
            let y0 = at.1.saturating_sub(h / 2).min(scene.height - h);
            let cropped = cropped(&scene, [x0, y0, w, h]);
            if !self.still_fails(&cropped) {
                break;
            }
            best = (cropped, (at.0 - x0, at.1 - y0));
        }
        best
    }

    /// One triangle under the failing pixel if one alone still fails, else every triangle
    /// that can go, one at a time.
    fn fewest_triangles(&mut self, scene: Scene, at: (u32, u32)) -> Scene {
        let tris = triangles(&scene);
        let centre = [f64::from(at.0) + 0.5, f64::from(at.1) + 0.5];
        for t in tris.iter().filter(|t| covers(&scene, t, centre)) {
            let one = with_triangles(&scene, std::slice::from_ref(t));
            if self.still_fails(&one) {
                return one;
            }
        }
        let mut kept: Vec<[u32; 3]> = tris.into_iter().filter(|t| overlaps(&scene, t)).collect();
        let (mut i, mut reduced) = (0, None);
        while i < kept.len() && kept.len() > 1 {
            let mut fewer = kept.clone();
            fewer.remove(i);
            let candidate = with_triangles(&scene, &fewer);
            if self.still_fails(&candidate) {
                (kept, reduced) = (fewer, Some(candidate));
            } else {
                i += 1;
            }
        }
        // Without a successful drop, the overlapping triangles alone were never run.
        match reduced {
            Some(reduced) => reduced,
            None => {
                let overlapping = with_triangles(&scene, &kept);
                if self.still_fails(&overlapping) {
                    overlapping
                } else {
                    scene
                }
            }
        }
    }

    /// The vertex stage's failure on the coarsest mesh of its kind, then on a 16 x 16 image,
    /// each step kept only while the case still fails at `vertex`.
    fn coarsest_mesh(&mut self, scene: Scene) -> Scene {
        let mut coarse = scene.clone();
        match &mut coarse.mesh {
            MeshSpec::Torus { segments, .. } => *segments = [3, 3],
            MeshSpec::Sphere { stacks, slices } => (*stacks, *slices) = (2, 3),
            MeshSpec::Patch { grid, .. } => *grid = 1,
            MeshSpec::Quad { .. } | MeshSpec::Vertices(_) => {}
        }
        let mut best = scene;
        if self.still_fails(&coarse) {
            best = coarse;
        }
        let small = Scene {
            width: best.width.min(16),
            height: best.height.min(16),
            ..best.clone()
        };
        if self.still_fails(&small) {
            best = small;
        }
        best
    }

    /// Halves each procedural texture while the failure stays.
    fn smaller_textures(&mut self, mut scene: Scene) -> Scene {
        type Size = fn(&mut Scene) -> &mut u32;
        let sizes: [Size; 3] = [
            |s| &mut s.normal_map_size,
            |s| &mut s.cube_size,
            |s| &mut s.env_map_size,
        ];
        for size in sizes {
            while *size(&mut scene) > 1 {
                let mut smaller = scene.clone();
                *size(&mut smaller) /= 2;
                if !self.still_fails(&smaller) {
                    break;
                }
                scene = smaller;
            }
        }
        scene
    }
}

/// The scene with its set-up done: the clip-space vertices and stage inputs the GPU drew,
/// as `[mesh] kind = "vertices"`, only the coordinate sets the program reads.
pub fn as_explicit(scene: &Scene) -> Result<Scene> {
    let p = Prepared::new(scene)?;
    let sets = scene.technique.stages().len();
    let set = |k: usize| -> Vec<[f64; 4]> {
        if k < sets {
            p.vertices.iter().map(|v| v.tc[k].map(f64::from)).collect()
        } else {
            Vec::new()
        }
    };
    let front: Vec<u32> = p
        .mesh
        .indices
        .chunks_exact(3)
        .filter(|t| !scene.cull_back_faces() || front_facing(&p, t))
        .flatten()
        .copied()
        .collect();
    let mut out = scene.clone();
    // The set-up is done: the GPU set-up's outputs become explicit inputs like the CPU's.
    out.setup = crate::scene::Setup::Cpu;
    out.mesh = MeshSpec::Vertices(Box::new(compact(ExplicitVertices {
        positions: p.vertices.iter().map(|v| v.clip.map(f64::from)).collect(),
        indices: front,
        texcoord0: set(0),
        texcoord1: set(1),
        texcoord2: set(2),
        texcoord3: set(3),
    })));
    Ok(out)
}

/// Counter-clockwise in framebuffer coordinates is front-facing, as the pipeline's
/// VK_FRONT_FACE_COUNTER_CLOCKWISE with Vulkan's y-down framebuffer (Vulkan "Basic Polygon
/// Rasterization": the sign of the area a).
fn front_facing(p: &Prepared, t: &[u32]) -> bool {
    let s = t.iter().map(|&i| {
        let c = p.vertices[i as usize].clip;
        [f64::from(c[0] / c[3]), f64::from(c[1] / c[3])]
    });
    let [a, b, c]: [[f64; 2]; 3] = s.collect::<Vec<_>>().try_into().expect("three");
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]) < 0.0
}

/// The window [x0, y0, w, h] of the image as a w x h image: NDC x' = (x + 1) W / w -
/// 2 x0 / w - 1, an affine map of clip space (x' = a x + b w), so perspective-correct
/// interpolation and every pixel's inputs stay as they were; expectations move with the window.
fn cropped(scene: &Scene, [x0, y0, w, h]: [u32; 4]) -> Scene {
    let mut out = scene.clone();
    let (big_w, big_h) = (f64::from(scene.width), f64::from(scene.height));
    let map = |c: f64, cw: f64, big: f64, origin: u32, side: u32| {
        let (o, s) = (f64::from(origin), f64::from(side));
        c * big / s + cw * ((big - 2.0 * o) / s - 1.0)
    };
    if let MeshSpec::Vertices(v) = &mut out.mesh {
        for p in &mut v.positions {
            p[0] = map(p[0], p[3], big_w, x0, w);
            p[1] = map(p[1], p[3], big_h, y0, h);
        }
    }
    (out.width, out.height) = (w, h);
    out.expect.retain_mut(|e| {
        let inside = e.at[0] >= x0 && e.at[1] >= y0 && e.at[0] < x0 + w && e.at[1] < y0 + h;
        e.at[0] -= x0.min(e.at[0]);
        e.at[1] -= y0.min(e.at[1]);
        if e.at.len() == 4 {
            e.at[2] = e.at[2].min(w - e.at[0]);
            e.at[3] = e.at[3].min(h - e.at[1]);
        }
        inside
    });
    out
}

fn vertices(scene: &Scene) -> &ExplicitVertices {
    match &scene.mesh {
        MeshSpec::Vertices(v) => v,
        _ => unreachable!("reduction works on explicit vertices"),
    }
}

fn triangles(scene: &Scene) -> Vec<[u32; 3]> {
    vertices(scene)
        .indices()
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect()
}

fn screen(scene: &Scene, i: u32) -> [f64; 2] {
    let p = vertices(scene).positions[i as usize];
    [
        (p[0] / p[3] + 1.0) * f64::from(scene.width) / 2.0,
        (p[1] / p[3] + 1.0) * f64::from(scene.height) / 2.0,
    ]
}

/// Whether the triangle's screen-space box meets the image.
fn overlaps(scene: &Scene, t: &[u32; 3]) -> bool {
    let s = t.map(|i| screen(scene, i));
    let lo = |k: usize| s.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let hi = |k: usize| s.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
    hi(0) >= 0.0
        && hi(1) >= 0.0
        && lo(0) <= f64::from(scene.width)
        && lo(1) <= f64::from(scene.height)
}

/// Whether the point lies inside the triangle (either winding) in screen space.
fn covers(scene: &Scene, t: &[u32; 3], p: [f64; 2]) -> bool {
    let [a, b, c] = t.map(|i| screen(scene, i));
    let edge =
        |u: [f64; 2], v: [f64; 2]| (v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0]);
    let e = [edge(a, b), edge(b, c), edge(c, a)];
    e.iter().all(|&v| v >= 0.0) || e.iter().all(|&v| v <= 0.0)
}

/// The scene with only `tris`, its unused vertices dropped.
fn with_triangles(scene: &Scene, tris: &[[u32; 3]]) -> Scene {
    let mut out = scene.clone();
    let mut v = vertices(scene).clone();
    v.indices = tris.iter().flatten().copied().collect();
    out.mesh = MeshSpec::Vertices(Box::new(compact(v)));
    out
}

/// Keeps only the vertices the indices name, renumbered in order of first use.
fn compact(v: ExplicitVertices) -> ExplicitVertices {
    let mut order: Vec<u32> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let indices = v
        .indices()
        .iter()
        .map(|&i| {
            *index.entry(i).or_insert_with(|| {
                order.push(i);
                order.len() as u32 - 1
            })
        })
        .collect();
    let pick = |set: &Vec<[f64; 4]>| -> Vec<[f64; 4]> {
        if set.is_empty() {
            Vec::new()
        } else {
            order.iter().map(|&i| set[i as usize]).collect()
        }
    };
    ExplicitVertices {
        positions: pick(&v.positions),
        indices,
        texcoord0: pick(&v.texcoord0),
        texcoord1: pick(&v.texcoord1),
        texcoord2: pick(&v.texcoord2),
        texcoord3: pick(&v.texcoord3),
    }
}
