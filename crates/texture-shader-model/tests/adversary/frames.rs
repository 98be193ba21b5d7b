//! Whole frames: the adversary draws a mesh at 32 x 32 (rasterization, helper invocations,
//! derivatives, λ) and the model's verdict (`verdict::judge`) judges its colours and probes
//! as it judges a driver's.

use spec_adversary::{Adversary, Geometry, Hits, Limits, Seed, SeedKind};
use texture_shader_model::freedoms::Tier;
use texture_shader_model::program::{LodMode, Technique};
use texture_shader_model::verdict::{judge, Drawn};
use texture_shader_model::{Geometry as ModelGeometry, ModelFrame, Precision, Vertex};

use super::fixtures::Scene;
use super::meshes::Mesh;

/// The clear colour, a grey no cube face has.
pub const CLEAR: [f32; 4] = [0.25, 0.25, 0.25, 1.0];

/// The stages whose tightness a run measures: the probed ones, the vertex stage, λ.
pub const REACHED: [&str; 8] = [
    "operand",
    "dots",
    "eye",
    "lookup",
    "face",
    "vertex",
    "stage-0 λ",
    "dependent λ",
];

/// The frames' side.
pub const SIZE: u32 = 32;

/// A run of frames.
#[derive(Default)]
pub struct FrameTally {
    pub frames: usize,
    pub pass: usize,
    pub quality_warning: usize,
    pub fail: usize,
    pub spec_not_pass: usize,
    /// The largest observed/allowed per probed stage (`STAGES`), then the vertex stage and
    /// the two lookups' λ.
    pub reach: [f64; 8],
    pub hits: Hits,
    pub first: Vec<String>,
}

impl FrameTally {
    pub fn merge(mut self, o: FrameTally) -> FrameTally {
        self.frames += o.frames;
        self.pass += o.pass;
        self.quality_warning += o.quality_warning;
        self.fail += o.fail;
        self.spec_not_pass += o.spec_not_pass;
        self.reach = std::array::from_fn(|k| self.reach[k].max(o.reach[k]));
        self.hits.add(&o.hits);
        self.first.extend(o.first);
        self.first.truncate(8);
        self
    }

    pub fn report(&self) -> String {
        let mut out = format!(
            "frames: {} frames of {SIZE} x {SIZE}: Pass {}, QualityWarning {}, Fail {}; spec-only seeds not Pass {}\n",
            self.frames, self.pass, self.quality_warning, self.fail, self.spec_not_pass
        );
        out.push_str("tightness (max observed / allowed per probed stage, spec-only seeds):");
        for (k, s) in REACHED.iter().enumerate() {
            out.push_str(&format!(" {s} {:.3}", self.reach[k]));
        }
        out.push_str("\nhits per row:\n");
        out.push_str(&self.hits.table());
        for f in &self.first {
            out.push_str(&format!("counterexample: {f}\n"));
        }
        out
    }
}

/// The model's frame of `scene` drawn over `mesh`'s indices with `vertices` (the mesh's own,
/// or what the GPU set-up wrote), at `precision`.
pub fn model_frame<'a>(
    scene: &'a Scene,
    vertices: &'a [Vertex],
    mesh: &'a Mesh,
    precision: Precision,
) -> ModelFrame<'a> {
    ModelFrame::new(
        ModelGeometry {
            vertices,
            indices: &mesh.indices,
            width: SIZE,
            height: SIZE,
            cull_back: mesh.cull_back,
        },
        scene.program,
        scene.textures(),
        precision,
        CLEAR.map(f64::from),
    )
}

/// One frame drawn by `seed` and judged.
pub fn one(
    i: usize,
    scene: &Scene,
    mesh: &Mesh,
    seed: Seed,
    device: Precision,
    tally: &mut FrameTally,
) {
    let textures = scene.textures();
    let adversary = Adversary::new(seed);
    let draw = adversary.draw_of(scene.program, &textures, Limits::PROFILE);
    // With the GPU set-up the fragment stages read what the adversary's vertex stage wrote,
    // once the vertex stage is in bounds, as the application's `judge_vertices` does.
    let technique = scene.program.technique;
    let mut vertex_hits = Hits::default();
    let (vertices, vertex) = match &mesh.setup {
        Some((block, object)) => {
            let (v, probe, hits) =
                spec_adversary::vertex::set_up((seed, u64::MAX), block, object, (technique, false));
            vertex_hits = hits;
            let measures = texture_shader_model::vertex::vertex_measures(
                block,
                object,
                technique,
                false,
                &probe,
                (SIZE, SIZE),
            );
            let stage = texture_shader_model::vertex::vertex_stage(&measures);
            let own = if stage.non_finite == 0 && stage.max_ratio <= 1.0 {
                v
            } else {
                mesh.vertices.clone()
            };
            (own, Some(stage))
        }
        None => (mesh.vertices.clone(), None),
    };
    let geometry = Geometry {
        vertices: &vertices,
        indices: &mesh.indices,
        size: (SIZE, SIZE),
        cull_back: mesh.cull_back,
        clear: CLEAR,
    };
    let frame = adversary.draw(&draw, &geometry);
    let frame_at = |precision: Precision| model_frame(scene, &vertices, mesh, precision);
    let drawn = Drawn {
        rgba: &frame.rgba,
        probes: &frame.probes,
        probe_colours_differ: false,
    };
    let mipmapped = textures.levels.any();
    let j = judge(frame_at, device, &drawn, vertex, mipmapped);
    if std::env::var("ADVERSARY_ONLY_FRAME").is_ok() {
        println!("verdict {:?}\nlod {:?}", j.verdict, j.report.lod);
        if let Some(st) = j.report.stages.iter().find(|s| s.max_ratio > 1.0) {
            let (x, y) = st.worst_pixel.unwrap();
            let at = (y * SIZE + x) as usize;
            let m = frame_at(device);
            println!(
                "stage {} at ({x},{y}): adversary probes {:?}",
                st.stage,
                frame.probes.iter().map(|p| p[at]).collect::<Vec<_>>()
            );
            println!("truth {:?}", m.truth_at(x, y));
            println!("stage boxes {:?}", m.stage_boxes(x, y).map(|b| b.0));
            println!("coords {:?}", m.nominal_coordinates(x, y));
            let r = texture_shader_model::raster::Raster::new(
                &vertices,
                &mesh.indices,
                SIZE,
                SIZE,
                8,
                mesh.cull_back,
                2.0 / 256.0,
            );
            let cov = r.at(x, y);
            for t in &r.triangles {
                if t.vertices.contains(&31) && t.vertices.contains(&45) {
                    println!(
                        "model tri {:?} p {:?} area2 {} doubt {} culled {}",
                        t.vertices, t.p, t.area2, t.culling_in_doubt, t.culled_here
                    );
                }
            }
            println!(
                "model nominal {:?} alternatives {:?}",
                cov.nominal
                    .map(|f| (r.triangles[f.triangle].vertices, f.depth)),
                cov.alternatives
                    .iter()
                    .map(|f| (r.triangles[f.triangle].vertices, f.depth))
                    .collect::<Vec<_>>()
            );
            let tris = spec_adversary::raster::set_up(
                (seed, u64::MAX),
                adversary.raster,
                &vertices,
                &mesh.indices,
                (SIZE, SIZE),
                (8, mesh.cull_back),
            );
            for t in &tris {
                if t.v.contains(&31) && t.v.contains(&45) {
                    println!("adversary tri {:?} snapped {:?}", t.v, t.snapped);
                }
                if t.covers(adversary.raster, x, y) {
                    let mut ch = spec_adversary::Chooser::new(seed, 1);
                    let (w, z) = t.weights(&mut spec_adversary::arith::Arith { ch: &mut ch }, x, y);
                    println!("adversary covers: {:?} depth {z} weights {w:?}", t.v);
                }
            }
        }
        if let Some(l) = j.report.lod.iter().find(|l| l.outside > 0) {
            let (x, y) = l.worst_pixel.unwrap();
            let (x0, y0) = (x & !1, y & !1);
            let m = frame_at(device);
            for (qx, qy) in [(x0, y0), (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1)] {
                let at = (qy * SIZE + qx) as usize;
                println!(
                    "({qx},{qy}) adversary operand {:?} lookup {:?} truth {:?}",
                    frame.probes[0][at],
                    frame.probes[3][at],
                    m.truth_at(qx, qy).map(|t| (t.n, t.st_prime))
                );
            }
        }
        let relaxed = frame_at(device.relaxed());
        let c = texture_shader_model::verdict::check(&relaxed, &frame.rgba);
        if let Some((x, y)) = c.first_failure {
            let at = (y * SIZE + x) as usize;
            println!(
                "pixel ({x}, {y}) rgba {:?} probes {:?}",
                &frame.rgba[at * 4..at * 4 + 4],
                frame.probes.iter().map(|p| p[at]).collect::<Vec<_>>()
            );
            println!("reference {:?}", &relaxed.reference[at * 4..at * 4 + 4]);
            println!("candidates {:?}", relaxed.candidates(x, y));
            println!("truth {:?}", relaxed.truth_at(x, y));
        }
    }
    tally.frames += 1;
    tally.hits.add(&frame.hits);
    tally.hits.add(&vertex_hits);
    if seed.kind == SeedKind::Spec {
        for s in &j.report.stages {
            if let Some(k) = REACHED.iter().position(|n| *n == s.stage) {
                if s.max_ratio.is_finite() {
                    tally.reach[k] = tally.reach[k].max(s.max_ratio);
                }
            }
        }
        for l in &j.report.lod {
            let k = if l.lookup == "stage0" { 6 } else { 7 };
            tally.reach[k] = tally.reach[k].max(l.max_reach);
        }
    }
    let what = |v: &texture_shader_model::verdict::Verdict| {
        format!(
            "{} frame {i} seed {} at `{}`: {}; {}; {}",
            v.tier.word(),
            seed.name(),
            v.stage,
            v.detail,
            scene.label,
            mesh.label
        )
    };
    match j.verdict.tier {
        Tier::Pass => tally.pass += 1,
        Tier::QualityWarning => {
            tally.quality_warning += 1;
            if seed.kind == SeedKind::Spec {
                tally.spec_not_pass += 1;
                tally.first.push(what(&j.verdict));
            }
        }
        Tier::Fail => {
            tally.fail += 1;
            if seed.kind == SeedKind::Spec {
                tally.spec_not_pass += 1;
            }
            tally.first.push(what(&j.verdict));
        }
    }
}

/// The frame programs: every technique, mip-mapped or not, implicit LOD or the chain rule's.
pub fn programs(rng: &mut fastrand::Rng, n: usize) -> Vec<Scene> {
    const TECHNIQUES: [Technique; 5] = [
        Technique::Reflect,
        Technique::PerVertex,
        Technique::Offset,
        Technique::OffsetScale,
        Technique::DotTexture2d,
    ];
    (0..n)
        .map(|i| {
            let t = TECHNIQUES[i % TECHNIQUES.len()];
            let mut s = if (i / TECHNIQUES.len()) % 2 == 1 {
                super::fixtures::mipmapped(rng, t)
            } else {
                super::fixtures::scene(rng, t)
            };
            if t != Technique::PerVertex && rng.u32(0..4) == 0 {
                s.program.lod = LodMode::Gradients;
                s.label.push_str(" lod gradients");
            }
            s
        })
        .collect()
}
