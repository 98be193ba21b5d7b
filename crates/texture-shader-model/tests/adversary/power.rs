//! A wrong driver is flagged. The adversary's frames, each a Pass, are made wrong after the
//! fact as the planted GLSL bugs make a driver wrong (tests/plant/mod.rs): R without its
//! factor 2, E negated, the fetched normal three steps off, a colour off, λ a level off. The
//! same verdict code must then Fail, at the stage the bug is in. The soundness runs show the
//! bounds hold every conformant choice; this shows they are not so wide that a bug passes.

use spec_adversary::{Adversary, Frame, Geometry, Limits, Seed, SeedKind};
use texture_shader_model::freedoms::Tier;
use texture_shader_model::program::Technique;
use texture_shader_model::verdict::{judge, Drawn, Verdict, LOD_STAGE};

use super::fixtures::{self, Scene};
use super::frames::{model_frame, CLEAR, SIZE};
use super::meshes::{self, Mesh};

/// A bug, made after the fact on a conformant frame.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bug {
    /// R = (N'.E)/(N'.N') N' - E.
    NoFactor2,
    /// E = -(q1, q2, q3), and R with it.
    EyeNegated,
    /// The fetched normal high in x, beyond the relaxed tolerance of its format.
    OperandOff,
    /// Every colour 40 steps off in red.
    ColourOff,
    /// The cube lookup's λ a level high (mip-mapped scenes).
    LambdaOff,
    /// Both: the λ's Fail stands before the colours' (`verdict::combined`).
    LambdaAndColourOff,
    /// The fetched normal three steps high in x: beyond the Pass bound, within the relaxed
    /// one for SNORM8, R16G16_SNORM and half floats.
    OperandSlightlyOff,
    /// That and R's factor 2 dropped: the Fail names `lookup`, where the normal alone is a
    /// QualityWarning.
    OperandSlightlyOffAndNoFactor2,
}

const BUGS: [(Bug, &str); 8] = [
    (Bug::NoFactor2, "lookup"),
    (Bug::EyeNegated, "eye"),
    (Bug::OperandOff, "operand"),
    (Bug::ColourOff, "colour"),
    (Bug::LambdaOff, LOD_STAGE),
    (Bug::LambdaAndColourOff, LOD_STAGE),
    (Bug::OperandSlightlyOff, "operand"),
    (Bug::OperandSlightlyOffAndNoFactor2, "lookup"),
];

fn dot(a: [f32; 4], b: [f32; 4]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The frame with `bug` in it.
fn planted(
    frame: &Frame,
    bug: Bug,
    (operand_error, step): (f32, f32),
) -> (Vec<u8>, [Vec<[f32; 4]>; 4]) {
    let mut rgba = frame.rgba.clone();
    let mut probes = frame.probes.clone();
    for p in 0..probes[0].len() {
        let (n_prime, e) = (probes[1][p], probes[2][p]);
        // Where N' is 0 (no fragment, or the guard's case) R is the guard's, not the bug's.
        let guarded = dot(n_prime, n_prime) == 0.0;
        match bug {
            Bug::NoFactor2 | Bug::EyeNegated if guarded => {}
            Bug::OperandSlightlyOffAndNoFactor2 if guarded => {}
            Bug::OperandSlightlyOff => probes[0][p][0] += 3.0 * step,
            Bug::NoFactor2 | Bug::OperandSlightlyOffAndNoFactor2 => {
                if bug == Bug::OperandSlightlyOffAndNoFactor2 {
                    probes[0][p][0] += 3.0 * step;
                }
                let k = dot(n_prime, e) / dot(n_prime, n_prime);
                let r = &mut probes[3][p];
                (0..3).for_each(|c| r[c] = k * n_prime[c] - e[c]);
            }
            Bug::EyeNegated => {
                (0..3).for_each(|c| probes[2][p][c] = -e[c]);
                let k = 2.0 * dot(n_prime, e) / dot(n_prime, n_prime);
                (0..3).for_each(|c| probes[3][p][c] = e[c] - k * n_prime[c]);
            }
            Bug::OperandOff => probes[0][p][0] += operand_error,
            Bug::ColourOff => rgba[4 * p] = rgba[4 * p].wrapping_add(40),
            Bug::LambdaOff => probes[3][p][3] += 1.0,
            Bug::LambdaAndColourOff => {
                probes[3][p][3] += 1.0;
                rgba[4 * p] = rgba[4 * p].wrapping_add(40);
            }
        }
    }
    (rgba, probes)
}

/// The verdict, and the comparison's mean error against the reference (in 8-bit steps).
fn verdict(scene: &Scene, mesh: &Mesh, rgba: &[u8], probes: &[Vec<[f32; 4]>; 4]) -> (Verdict, f64) {
    let textures = scene.textures();
    let frame_at = |precision| model_frame(scene, &mesh.vertices, mesh, precision);
    let drawn = Drawn {
        rgba,
        probes,
        probe_colours_differ: false,
    };
    let j = judge(
        frame_at,
        super::device(),
        &drawn,
        None,
        textures.levels.any(),
    );
    (j.verdict, j.comparison.mean_error)
}

/// The fetched normal's error the bug adds: twice the CTS's relaxed LINEAR tolerance for the
/// format (the freedoms table's FilterArithmetic row: SNORM8 four steps, R16G16_SNORM and half
/// floats 2^-7), four steps of UNORM8, which has none; a bug within it is a QualityWarning.
/// And one step of the format.
fn operand_error(scene: &Scene) -> (f32, f32) {
    use texture_shader_model::texture::NormalFormat;
    match scene.program.normal_format {
        NormalFormat::Rgb8 => (4.0 * 2.0 / 255.0, 2.0 / 255.0),
        NormalFormat::Hilo8 => (8.0 / 127.0, 1.0 / 127.0),
        NormalFormat::Hilo16 => (2f32.powi(-6), 1.0 / 32767.0),
        NormalFormat::Rgba16f => (2f32.powi(-6), 2f32.powi(-11)),
    }
}

/// The scene with a flat normal map, tilted a little, and its chain rebuilt: R then varies
/// only with the eye, so its λ is known to within the spec's freedoms and a level off shows.
/// (Over the fixtures' random normals the quad's λ interval spans a level and more.)
fn flat(mut scene: Scene) -> Scene {
    use texture_shader_model::texture::mip::{Chains, MipRule};
    let format = scene.program.normal_format;
    let size = scene.stage0.width;
    let n = glam::DVec3::new(0.2, -0.1, 1.0).normalize();
    scene.stage0 = format.encode(size, &vec![n; (size * size) as usize]);
    let rule = match format {
        texture_shader_model::texture::NormalFormat::Rgb8 => MipRule::UnitNormal,
        _ => MipRule::Average,
    };
    scene.chains = Chains::build(
        Some((&scene.stage0, rule)),
        Some(&scene.mag),
        Some(&scene.env),
        Some(&scene.cube),
    );
    scene.label.push_str(" flat normals");
    scene
}

#[test]
fn a_wrong_driver_fails_at_the_stage_of_its_bug() {
    let mut rng = fastrand::Rng::with_seed(4343);
    let seeds = Seed::family(SeedKind::Spec, 4);
    let mut failed = [0usize; BUGS.len()];
    let mut judged = [0usize; BUGS.len()];
    let mut wrong_stage = Vec::new();
    for k in 0..24 {
        let scene = if k % 2 == 1 {
            flat(fixtures::mipmapped(&mut rng, Technique::Reflect))
        } else {
            fixtures::scene(&mut rng, Technique::Reflect)
        };
        let mesh = meshes::mesh(&mut rng, Technique::Reflect, k % 3);
        let seed = seeds[k % seeds.len()];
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
        let (own, _) = verdict(&scene, &mesh, &frame.rgba, &frame.probes);
        assert_eq!(own.tier, Tier::Pass, "{}: {}", scene.label, own.detail);
        let nominal = Adversary::with_rows(seed, 0);
        let plain = nominal.draw(
            &nominal.draw_of(scene.program, &textures, Limits::PROFILE),
            &geometry,
        );
        let (_, nominal_mean) = verdict(&scene, &mesh, &plain.rgba, &plain.probes);
        // The reference is the nominal image: the adversary with every row nominal (RTE, no
        // fusing, exact weights) differs from it by fp32 rounding and the output code's tie,
        // a step at few pixels (mean 0.33 steps at most, measured); a model that filters or
        // fetches wrongly moves its reference at every pixel a lookup reads.
        assert!(
            nominal_mean < 1.0,
            "{}: the nominal frame is {nominal_mean} steps from the reference on average",
            scene.label
        );
        let (mut lambda_failed, mut slightly) = (false, Tier::Pass);
        for (b, &(bug, stage)) in BUGS.iter().enumerate() {
            // Both bugs at once name the λ where the λ alone fails, else the colour.
            let stage = match bug {
                Bug::LambdaAndColourOff if !lambda_failed => "colour",
                Bug::OperandSlightlyOffAndNoFactor2 if slightly == Tier::Fail => "operand",
                _ => stage,
            };
            let lambda = matches!(bug, Bug::LambdaOff | Bug::LambdaAndColourOff);
            if lambda && !textures.levels.any() {
                continue;
            }
            let (rgba, probes) = planted(&frame, bug, operand_error(&scene));
            let (v, _) = verdict(&scene, &mesh, &rgba, &probes);
            judged[b] += 1;
            if bug == Bug::OperandSlightlyOff {
                slightly = v.tier;
            }
            if v.tier == Tier::Fail {
                failed[b] += 1;
                lambda_failed |= bug == Bug::LambdaOff;
                if !v.stage.starts_with(stage) && !v.detail.contains(stage) {
                    wrong_stage.push(format!("{bug:?} failed at {}: {}", v.stage, v.detail));
                }
            }
        }
    }
    let table: Vec<String> = BUGS
        .iter()
        .enumerate()
        .map(|(b, (bug, _))| format!("{bug:?} {} of {}", failed[b], judged[b]))
        .collect();
    println!("a wrong driver: {}", table.join(", "));
    // λ a level high fails wherever the spec's interval is narrower than a level; where the
    // quad's neighbours reach it, it is the CTS's QualityWarning, and where every λ of the
    // frame stays below level 0 (magnification), the lookup is the same and it may pass.
    let (lambda, both, slightly, slightly_and_r) = (4, 5, 6, 7);
    assert_eq!(
        failed[..lambda],
        judged[..lambda],
        "every planted frame fails: {table:?}"
    );
    assert!(failed[lambda] * 3 >= judged[lambda] * 2, "{table:?}");
    // Three steps of a format the CTS relaxes may be a QualityWarning alone, but not with R
    // wrong too, which must be named.
    assert!(failed[slightly] < judged[slightly], "{table:?}");
    for k in [both, slightly_and_r] {
        assert_eq!(failed[k], judged[k], "{table:?}");
    }
    assert!(wrong_stage.is_empty(), "{wrong_stage:#?}");
}
