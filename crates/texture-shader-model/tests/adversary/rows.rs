//! No harmless adversary: for every row of the freedoms table, taking that row's choices alone
//! (every other row nominal) moves at least one result or probe off what the nominal
//! implementation computes, on inputs where the row applies. A row whose choice moved nothing
//! would be a freedom the soundness runs never exercised.

use spec_adversary::arith::Arith;
use spec_adversary::{Adversary, Chooser, Pattern, Seed, SeedKind};
use texture_shader_model::freedoms::{FreedomId, FREEDOMS};
use texture_shader_model::program::{ReflectForm, Technique};
use texture_shader_model::MipMode;

use super::fixtures::{self, Scene};
use super::frames::{CLEAR, SIZE};
use super::meshes::{self, Mesh};

/// Everything an adversary computed for one input, as numbers to compare.
type Outputs = Vec<f32>;

fn fragment_outputs(
    adversary: &Adversary,
    scene: &Scene,
    coordinates: [[f64; 4]; 4],
    stream: u64,
) -> Outputs {
    let textures = scene.textures();
    let draw = adversary.draw_of(scene.program, &textures, spec_adversary::Limits::PROFILE);
    let (inv, rgba, _) = adversary.fragment(&draw, coordinates, stream);
    let mut out: Outputs = [inv.operand, inv.dots, inv.eye, inv.coords].concat();
    out.extend(inv.colour);
    out.extend(rgba.map(f32::from));
    out
}

fn frame_outputs(adversary: &Adversary, scene: &Scene, mesh: &Mesh) -> Outputs {
    let textures = scene.textures();
    let draw = adversary.draw_of(scene.program, &textures, spec_adversary::Limits::PROFILE);
    let (vertices, mut out) = match &mesh.setup {
        Some((block, object)) => {
            let (v, probe, _) = spec_adversary::vertex::set_up(
                (adversary.seed, adversary.rows),
                block,
                object,
                (scene.program.technique, false),
            );
            (v, probe.iter().flatten().flatten().copied().collect())
        }
        None => (mesh.vertices.clone(), Vec::new()),
    };
    let geometry = spec_adversary::Geometry {
        vertices: &vertices,
        indices: &mesh.indices,
        size: (SIZE, SIZE),
        cull_back: mesh.cull_back,
        clear: CLEAR,
    };
    let f = adversary.draw(&draw, &geometry);
    out.extend(f.rgba.iter().map(|&b| f32::from(b)));
    for p in &f.probes {
        out.extend(p.iter().flatten());
    }
    out
}

/// Whether two runs differ (NaN equal to NaN).
fn differ(a: &Outputs, b: &Outputs) -> bool {
    a.len() != b.len()
        || a.iter()
            .zip(b)
            .any(|(x, y)| x.to_bits() != y.to_bits() && !(x.is_nan() && y.is_nan()))
}

/// The inputs a row is tried on: random fragments and frames of every program, and the
/// special cases a row needs (denormal operands, exact cube ties and corners).
struct Inputs {
    fragments: Vec<(Scene, [[f64; 4]; 4])>,
    frames: Vec<(Scene, Mesh)>,
}

fn inputs() -> Inputs {
    let mut rng = fastrand::Rng::with_seed(7);
    let techniques = [
        Technique::Reflect,
        Technique::PerVertex,
        Technique::Offset,
        Technique::OffsetScale,
        Technique::DotTexture2d,
    ];
    let mut fragments = Vec::new();
    for i in 0..200 {
        let scene = fixtures::scene(&mut rng, techniques[i % 5]);
        let c = super::fragments::coordinates(&mut rng, &scene);
        fragments.push((scene, c));
    }
    // Denormal rows: the dot products' operands and results below the least normal.
    let mut tiny = fixtures::scene(&mut rng, Technique::DotTexture2d);
    tiny.filters[0] = texture_shader_model::Filter::Nearest;
    fragments.push((
        tiny,
        [
            [0.5, 0.5, 0.0, 1.0],
            [3e-39, 2e-39, 5e-39, 0.0],
            [1e-39, 4e-39, 2e-39, 0.0],
            [0.0; 4],
        ],
    ));
    // Exact ties and a corner of the cube, LINEAR (a corner texel) and NEAREST.
    for filter in [
        texture_shader_model::Filter::Linear,
        texture_shader_model::Filter::Nearest,
    ] {
        for r in [
            [1.0, 1.0, 1.0],
            [-1.0, 1.0, -1.0],
            [1.0, 1.0, 0.3],
            [0.999, 1.0, 0.998],
        ] {
            let mut s = fixtures::scene(&mut rng, Technique::PerVertex);
            s.filters[2] = filter;
            s.mips[2] = MipMode::Nearest;
            fragments.push((s, [[r[0], r[1], r[2], 1.0], [0.0; 4], [0.0; 4], [0.0; 4]]));
        }
    }
    // The fp16 formulation, and the normalize form's inversesqrt.
    for form in [ReflectForm::Fp16, ReflectForm::Normalize] {
        let mut s = fixtures::scene(&mut rng, Technique::Reflect);
        s.program.reflect_form = form;
        let c = super::fragments::coordinates(&mut rng, &s);
        fragments.push((s, c));
    }
    let mut frames = Vec::new();
    for i in 0..30 {
        let t = techniques[i % 5];
        let scene = if i % 2 == 0 {
            fixtures::mipmapped(&mut rng, t)
        } else {
            fixtures::scene(&mut rng, t)
        };
        let mesh = meshes::mesh(&mut rng, t, i % 3);
        frames.push((scene, mesh));
    }
    // A GPU set-up for every technique.
    for t in techniques {
        loop {
            let mesh = meshes::mesh(&mut rng, t, 1);
            if mesh.setup.is_some() {
                frames.push((fixtures::scene(&mut rng, t), mesh));
                break;
            }
        }
    }
    Inputs { fragments, frames }
}

/// Whether `row`'s choices alone move an output under some seed.
fn moves(row: FreedomId, inputs: &Inputs) -> Option<String> {
    let kind = if model_relaxed_only(row) {
        SeedKind::Cts
    } else {
        SeedKind::Spec
    };
    let mut seeds: Vec<Seed> = (0..6)
        .map(|n| Seed {
            kind,
            pattern: Pattern::Random(n),
        })
        .collect();
    seeds.extend(
        [Pattern::Low, Pattern::High, Pattern::Alternating].map(|pattern| Seed { kind, pattern }),
    );
    for seed in seeds {
        let (on, off) = (
            Adversary::with_rows(seed, 1 << row as u64),
            Adversary::with_rows(seed, 0),
        );
        for (i, (scene, c)) in inputs.fragments.iter().enumerate() {
            if differ(
                &fragment_outputs(&on, scene, *c, i as u64),
                &fragment_outputs(&off, scene, *c, i as u64),
            ) {
                return Some(format!(
                    "fragment {i} ({}) under {}",
                    scene.label,
                    seed.name()
                ));
            }
        }
        for (i, (scene, mesh)) in inputs.frames.iter().enumerate() {
            if differ(
                &frame_outputs(&on, scene, mesh),
                &frame_outputs(&off, scene, mesh),
            ) {
                return Some(format!(
                    "frame {i} ({}; {}) under {}",
                    scene.label,
                    mesh.label,
                    seed.name()
                ));
            }
        }
    }
    None
}

/// The rows whose choices exist only at the relaxed tier (the CTS's tolerance is their only
/// freedom): tried with CTS-tolerance seeds.
fn model_relaxed_only(row: FreedomId) -> bool {
    row == FreedomId::CubeLod
}

/// A NEAREST mipmap at d' = k + 1/2 exactly: the two roundings the spec allows read
/// different levels. (λ lands on a half level with probability 0 in a frame, so the row is
/// shown on the level selection itself.)
fn mip_rounding_moves() -> bool {
    let seed = Seed {
        kind: SeedKind::Spec,
        pattern: Pattern::High,
    };
    let mut on = Chooser::new(seed, 0).only(FreedomId::MipRounding);
    let mut off = Chooser::new(seed, 0).nominal();
    let level = |ch: &mut Chooser| {
        spec_adversary::sample::level_weights(&mut Arith { ch }, MipMode::Nearest, 1.5, 4, 6)[0].0
    };
    level(&mut on) != level(&mut off)
}

#[test]
fn every_row_of_the_table_moves_a_result() {
    let inputs = inputs();
    let mut report = String::new();
    let mut harmless = Vec::new();
    for f in FREEDOMS {
        let moved = if f.id == FreedomId::MipRounding {
            mip_rounding_moves().then(|| "level_weights at d' = 1.5".to_string())
        } else {
            moves(f.id, &inputs)
        };
        match moved {
            Some(where_) => report.push_str(&format!("{:?}: moved {where_}\n", f.id)),
            None => harmless.push(f.id),
        }
    }
    super::write_report("rows", &report);
    assert!(
        harmless.is_empty(),
        "rows whose choice moves nothing: {harmless:?}\n{report}"
    );
}
