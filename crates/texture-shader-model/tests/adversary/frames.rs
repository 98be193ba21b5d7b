//! Whole frames: the adversary draws a mesh at 32 x 32 (rasterization, helper invocations,
//! derivatives, λ) and the model's verdict (`verdict::judge`) judges its colours and probes
//! as it judges a driver's.

use spec_adversary::{Adversary, Geometry, Hits, Limits, Seed, SeedKind};
use texture_shader_model::bounds::STAGES;
use texture_shader_model::freedoms::Tier;
use texture_shader_model::program::{LodMode, Technique};
use texture_shader_model::verdict::{judge, Drawn};
use texture_shader_model::{Geometry as ModelGeometry, ModelFrame, Precision};

use super::fixtures::Scene;
use super::meshes::Mesh;

/// The clear colour, a grey no cube face has.
pub const CLEAR: [f32; 4] = [0.25, 0.25, 0.25, 1.0];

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
    /// The largest observed/allowed per probed stage (`STAGES`).
    pub reach: [f64; 5],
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
        for (k, s) in STAGES.iter().enumerate() {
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
    let geometry = Geometry {
        vertices: &mesh.vertices,
        indices: &mesh.indices,
        size: (SIZE, SIZE),
        cull_back: mesh.cull_back,
        clear: CLEAR,
    };
    let frame = adversary.draw(&draw, &geometry);
    let frame_at = |precision: Precision| {
        ModelFrame::new(
            ModelGeometry {
                vertices: &mesh.vertices,
                indices: &mesh.indices,
                width: SIZE,
                height: SIZE,
                cull_back: mesh.cull_back,
            },
            scene.program,
            textures,
            precision,
            CLEAR.map(f64::from),
        )
    };
    let drawn = Drawn {
        rgba: &frame.rgba,
        probes: &frame.probes,
        probe_colours_differ: false,
    };
    let mipmapped = textures.levels.any();
    let j = judge(frame_at, device, &drawn, None, mipmapped);
    if std::env::var("ADVERSARY_ONLY_FRAME").is_ok() {
        println!("verdict {:?}\nlod {:?}", j.verdict, j.report.lod);
        for (x, y) in [(19u32, 14u32), (18, 14), (19, 15), (18, 15)] {
            let at = (y * SIZE + x) as usize;
            let m = frame_at(device);
            println!(
                "({x},{y}) adversary R/λ {:?} truth R {:?}",
                frame.probes[3][at],
                m.truth_at(x, y).map(|t| t.r)
            );
        }
        for p in [device, device.relaxed()] {
            let m = frame_at(p);
            let at = (18 * SIZE + 11) as usize;
            let inside = |v: f32| {
                let mut lookup = frame.probes[3].clone();
                lookup[at][3] = v;
                let stats = m.check_lod_probes(&frame.probes[0], &lookup);
                let base = m.check_lod_probes(&frame.probes[0], &frame.probes[3]);
                stats[0].outside < base[0].outside
                    || (stats[0].outside == base[0].outside && {
                        let mut l2 = frame.probes[3].clone();
                        l2[at][3] = 1e9;
                        m.check_lod_probes(&frame.probes[0], &l2)[0].outside > stats[0].outside
                    })
            };
            let vals: Vec<f32> = (-40..80)
                .map(|k| k as f32 * 0.1)
                .filter(|&v| inside(v))
                .collect();
            println!(
                "precision {:?}: λ accepted at (11,18) from {:?} to {:?}",
                p.mipmap_bits,
                vals.first(),
                vals.last()
            );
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
    if seed.kind == SeedKind::Spec {
        for s in &j.report.stages {
            if let Some(k) = STAGES.iter().position(|n| *n == s.stage) {
                if s.max_ratio.is_finite() {
                    tally.reach[k] = tally.reach[k].max(s.max_ratio);
                }
            }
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
