//! The spec's worst-case driver (crates/spec-adversary) against the model: every choice the
//! spec allows, at every operation, must give a Pass with spec-only seeds and never a Fail with
//! CTS-tolerance seeds. A Fail here is a Fail the suite would give a conformant driver.
//!
//! `ADVERSARY_FRAGMENTS` and `ADVERSARY_FRAMES` set the sizes (10^6 and 1,000 by default);
//! the report (per-row hit counts, per-stage tightness) goes to stdout and to
//! target/adversary/<test>.txt.

mod directions;
mod fixtures;
mod fragments;
mod frames;
mod meshes;
mod power;
mod regressions;
mod regressions_frames;
mod rows;

use rayon::prelude::*;
use spec_adversary::{Adversary, Hits, Limits, Seed, SeedKind};
use texture_shader_model::freedoms::FREEDOMS;
use texture_shader_model::program::Technique;
use texture_shader_model::{fragment, FragmentInputs, Precision};

use fixtures::Scene;
use fragments::{Reach, STAGES};

fn size(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// What a run of fragments gave.
#[derive(Default)]
struct Tally {
    fragments: usize,
    pass: usize,
    quality_warning: usize,
    fail: usize,
    spec_not_pass: usize,
    reach: Reach,
    hits: Hits,
    first: Vec<String>,
}

impl Tally {
    fn merge(mut self, o: Tally) -> Tally {
        self.fragments += o.fragments;
        self.pass += o.pass;
        self.quality_warning += o.quality_warning;
        self.fail += o.fail;
        self.spec_not_pass += o.spec_not_pass;
        self.reach = self.reach.max(o.reach);
        self.hits.add(&o.hits);
        self.first.extend(o.first);
        self.first.truncate(8);
        self
    }

    fn report(&self, what: &str) -> String {
        let mut out = format!(
            "{what}: {} fragments: Pass {}, QualityWarning {}, Fail {}; spec-only seeds not Pass {}\n",
            self.fragments, self.pass, self.quality_warning, self.fail, self.spec_not_pass
        );
        out.push_str("tightness (max reached / allowed half-width):");
        for (k, s) in STAGES.iter().enumerate().take(4) {
            out.push_str(&format!(" {s} {:.3}", self.reach.0[k]));
        }
        out.push_str("\nhits per row:\n");
        out.push_str(&self.hits.table());
        for f in &self.first {
            out.push_str(&format!("counterexample: {f}\n"));
        }
        out
    }
}

fn write_report(name: &str, text: &str) {
    println!("{text}");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/adversary");
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::write(dir.join(format!("{name}.txt")), text);
}

const TECHNIQUES: [Technique; 5] = [
    Technique::Reflect,
    Technique::PerVertex,
    Technique::Offset,
    Technique::OffsetScale,
    Technique::DotTexture2d,
];

fn scenes(n: usize) -> Vec<Scene> {
    let mut rng = fastrand::Rng::with_seed(43);
    (0..n)
        .map(|i| fixtures::scene(&mut rng, TECHNIQUES[i % TECHNIQUES.len()]))
        .collect()
}

/// The profile's limits, as the model reads them.
fn device() -> Precision {
    let l = Limits::PROFILE;
    Precision::for_device(l.sub_pixel_bits, l.sub_texel_bits).with_mipmap_bits(l.mipmap_bits)
}

/// One fragment judged: `Ok(true)` Pass, `Ok(false)` QualityWarning, `Err` Fail.
fn one(scene: &Scene, seed: Seed, i: usize, tally: &mut Tally) {
    let mut rng = fastrand::Rng::with_seed(i as u64);
    let coordinates = fragments::coordinates(&mut rng, scene);
    let textures = scene.textures();
    let adversary = Adversary::new(seed);
    let draw = adversary.draw_of(scene.program, &textures, Limits::PROFILE);
    let (inv, rgba, hits) = adversary.fragment(&draw, coordinates, i as u64);
    tally.fragments += 1;
    tally.hits.add(&hits);
    let ask = |precision| {
        let answer = fragment(&FragmentInputs {
            program: scene.program,
            textures,
            coordinates,
            precision,
        });
        fragments::judge(&answer, &inv, rgba, scene.program.technique)
    };
    if std::env::var("ADVERSARY_ONLY").is_ok_and(|v| v == i.to_string()) {
        let answer = fragment(&FragmentInputs {
            program: scene.program,
            textures,
            coordinates,
            precision: device(),
        });
        println!(
            "scene {}\nseed {}\ninvocation {inv:#?}\nrgba {rgba:?}\nanswer {answer:#?}",
            scene.label,
            seed.name()
        );
    }
    let verdict = match ask(device()) {
        Ok(reach) => {
            tally.reach = tally.reach.max(reach);
            tally.pass += 1;
            return;
        }
        Err(e) => e,
    };
    if seed.kind == SeedKind::Spec {
        tally.spec_not_pass += 1;
    }
    match ask(device().relaxed()) {
        Ok(_) if seed.kind == SeedKind::Cts => tally.quality_warning += 1,
        Ok(_) => {
            tally.quality_warning += 1;
            tally.first.push(format!("QualityWarning from a spec-only seed {} fragment {i}: {verdict}; {} at {coordinates:?}", seed.name(), scene.label));
        }
        Err(e) => {
            tally.fail += 1;
            tally.first.push(format!(
                "Fail, seed {} fragment {i}: {e}; {} at {coordinates:?}",
                seed.name(),
                scene.label
            ));
        }
    }
}

/// Over `n` fragments of every technique, format, filter and formulation, spec-only seeds all
/// Pass and CTS-tolerance seeds never Fail.
#[test]
fn a_million_adversarial_fragments_never_fail() {
    let n = size("ADVERSARY_FRAGMENTS", 1_000_000);
    let scenes = scenes(200);
    let mut seeds = Seed::family(SeedKind::Spec, 13);
    seeds.extend(Seed::family(SeedKind::Cts, 13));
    let tally = (0..n)
        .into_par_iter()
        .fold(Tally::default, |mut t, i| {
            let scene = &scenes[i % scenes.len()];
            let seed = seeds[(i / scenes.len()) % seeds.len()];
            one(scene, seed, i, &mut t);
            t
        })
        .reduce(Tally::default, Tally::merge);
    write_report("fragments", &tally.report("fragments"));
    assert_eq!(tally.fragments, n);
    assert_eq!(tally.fail, 0, "{}", tally.report("fragments"));
    assert_eq!(tally.spec_not_pass, 0, "{}", tally.report("fragments"));
    assert_eq!(FREEDOMS.len(), spec_adversary::choice::ROWS);
}

/// Over `n` frames of every technique at 32 x 32 (quads, spheres, tori, mip-mapped or not,
/// implicit or explicit LOD), spec-only seeds all Pass and CTS-tolerance seeds never Fail:
/// the verdict the suite gives a driver, from the same code.
#[test]
fn a_thousand_adversarial_frames_never_fail() {
    let n = size("ADVERSARY_FRAMES", 1000);
    let mut rng = fastrand::Rng::with_seed(1000);
    let programs = frames::programs(&mut rng, 40);
    let meshes: Vec<meshes::Mesh> = (0..120)
        .map(|i| {
            meshes::mesh(
                &mut rng,
                programs[i % programs.len()].program.technique,
                i % 3,
            )
        })
        .collect();
    let mut seeds = Seed::family(SeedKind::Spec, 9);
    seeds.extend(Seed::family(SeedKind::Cts, 9));
    let only: Option<usize> = std::env::var("ADVERSARY_ONLY_FRAME")
        .ok()
        .and_then(|v| v.parse().ok());
    let tally = (0..n)
        .into_par_iter()
        .filter(|i| only.is_none_or(|o| o == *i))
        .fold(frames::FrameTally::default, |mut t, i| {
            let scene = &programs[i % programs.len()];
            // A mesh made for the same technique: programs and meshes cycle together.
            let mesh = &meshes[(i % programs.len())
                + programs.len() * ((i / programs.len()) % (meshes.len() / programs.len()).max(1))];
            let seed = seeds[(i / programs.len()) % seeds.len()];
            frames::one(i, scene, mesh, seed, device(), &mut t);
            t
        })
        .reduce(frames::FrameTally::default, frames::FrameTally::merge);
    let report = tally.report();
    write_report("frames", &report);
    assert_eq!(tally.fail, 0, "{report}");
    assert_eq!(tally.spec_not_pass, 0, "{report}");
}
