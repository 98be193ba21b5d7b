//! The sweeps' and hard grids' check of R (`model::direction`), which judges R at a known
//! texel without a frame, against the adversary's R at the same texels: a spec-only seed within
//! the Strict bound, a CTS seed within the Relaxed one, the lane-wise check equal to the scalar
//! one bit for bit, and a wrong R beyond the bound wherever the test's own angle says it is.

use spec_adversary::arith::Arith;
use spec_adversary::program::{defined_direction, reflect, Draw};
use spec_adversary::{texel, Adversary, Chooser, Limits, Seed, SeedKind};
use texture_shader_model::bounds::Conversion;
use texture_shader_model::direction::{DirectionCheck, LANES};
use texture_shader_model::program::{ReflectForm, Technique};

use super::fixtures::{self, Scene};

/// The angle between a and b, by the test's own arithmetic (f64, clamped for acos).
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    (dot(a, b) / (dot(a, a) * dot(b, b)).sqrt())
        .clamp(-1.0, 1.0)
        .acos()
}

/// Constant rows and eye as the grids draw them: a tangent frame scaled between 1/8 and 8
/// (near-singular where the scales differ most), an eye vector up to grazing.
fn inputs(rng: &mut fastrand::Rng) -> ([[f32; 3]; 3], [f32; 3]) {
    let rows = [unit(rng), unit(rng), unit(rng)].map(|r| {
        let scale = 2f32.powf(rng.f32() * 6.0 - 3.0);
        r.map(|c| c * scale)
    });
    let e = unit(rng).map(|c| c * (0.5 + rng.f32()));
    (rows, e)
}

/// A random unit vector (the length floored so a near-zero draw stays finite).
fn unit(rng: &mut fastrand::Rng) -> [f32; 3] {
    let v = [rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5];
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-3);
    v.map(|c| c / n)
}

/// The exact R of the division form by the test's own arithmetic: N' = (T1.n, T2.n, T3.n),
/// R = 2 (N'.E)/(N'.N') N' - E, in f64.
fn exact_r(n: [f64; 3], rows: [[f64; 3]; 3], e: [f64; 3]) -> [f64; 3] {
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let np = rows.map(|r| dot(r, n));
    let k = 2.0 * dot(np, e) / dot(np, np);
    [0, 1, 2].map(|c| k * np[c] - e[c])
}

/// R as the adversary computes it from an exact stage-0 texel, through the guard.
fn adversary_r(
    draw: &Draw,
    ch: &mut Chooser,
    exact: [f64; 4],
    rows: [[f32; 3]; 3],
    e: [f32; 3],
) -> [f64; 3] {
    let fetched = texel::converted(ch, draw.program.normal_format.texel_format(), exact);
    let mut a = Arith { ch };
    let n = draw.operand(&mut a, fetched);
    let dots = rows.map(|r| a.dot3(r, n));
    let r = reflect(&mut a, draw.program.reflect_form, dots, e);
    defined_direction(r, e).map(f64::from)
}

/// One grid's texels: `LANES` texels of the scene's normal map at random positions.
fn texels(rng: &mut fastrand::Rng, scene: &Scene) -> [(u32, u32); LANES] {
    let t = &scene.stage0;
    std::array::from_fn(|_| (rng.u32(0..t.width), rng.u32(0..t.height)))
}

/// Each lane's (observed, allowed), checked equal to the scalar check's bits.
fn checked(
    check: &DirectionCheck,
    texels: &[[f64; 4]; LANES],
    form: ReflectForm,
    gpu: &[[f64; 3]; LANES],
) -> [(f64, f64); LANES] {
    let lanes = check.check_lanes(texels, form, gpu);
    for l in 0..LANES {
        let one = check.check(texels[l], form, gpu[l]);
        assert_eq!(
            (lanes[l].0.to_bits(), lanes[l].1.to_bits()),
            (one.0.to_bits(), one.1.to_bits()),
            "lane {l}: check_lanes {:?}, check {one:?}",
            lanes[l]
        );
    }
    lanes
}

#[test]
fn the_grids_check_of_r_holds_the_adversary_and_flags_a_wrong_r() {
    let seeds: Vec<Seed> = Seed::family(SeedKind::Spec, 3)
        .into_iter()
        .chain(Seed::family(SeedKind::Cts, 3))
        .collect();
    let (mut judged, mut wrong, mut flagged) = (0usize, 0usize, 0usize);
    for k in 0..400u64 {
        let mut rng = fastrand::Rng::with_seed(k);
        let scene = fixtures::scene(&mut rng, Technique::Reflect);
        let textures = scene.textures();
        let (rows, e) = inputs(&mut rng);
        let positions = texels(&mut rng, &scene);
        let model_texels = positions.map(|(x, y)| scene.stage0.texel(x, y));
        let exact = positions.map(|(x, y)| texel::exact_2d(&scene.stage0, x, y));
        let (format, form) = (scene.program.normal_format, scene.program.reflect_form);
        let rows64 = rows.map(|r| r.map(f64::from));
        let e64 = e.map(f64::from);
        for (i, seed) in seeds.iter().enumerate() {
            let adversary = Adversary::new(*seed);
            let draw = adversary.draw_of(scene.program, &textures, Limits::PROFILE);
            let conversion = match seed.kind {
                SeedKind::Spec => Conversion::Strict,
                SeedKind::Cts => Conversion::Relaxed,
            };
            let check = DirectionCheck::new(format, rows64, e64, conversion);
            let gpu: [[f64; 3]; LANES] = std::array::from_fn(|l| {
                let mut ch = Chooser::new(*seed, (k << 16) ^ ((i as u64) << 8) ^ l as u64);
                adversary_r(&draw, &mut ch, exact[l], rows, e)
            });
            for (l, (observed, allowed)) in checked(&check, &model_texels, form, &gpu)
                .into_iter()
                .enumerate()
            {
                judged += 1;
                let n = texture_shader_model::decode_normal::<f64>(format, model_texels[l]);
                let (truth, own) = (check.truth_at(model_texels[l]), exact_r(n, rows64, e64));
                // Both f64 by the same formula, summed perhaps in another order: a few ULP
                // (about 1e-15 rad); a wrong sum or row is off by far more than 1e-9.
                assert!(
                    angle(truth, own) < 1e-9,
                    "the check's truth {truth:?} is not R {own:?}"
                );
                assert!(
                    observed <= allowed,
                    "{} under {}: texel {:?} rows {rows:?} e {e:?}: R {:?} is {observed} from the truth, {allowed} allowed",
                    scene.label,
                    seed.name(),
                    model_texels[l],
                    gpu[l]
                );
            }
            // A wrong R: the reflect stage's factor 2 dropped (R = (N.E)/(N.N) N - E), where the
            // test's own angle puts it beyond twice the bound.
            let bad: [[f64; 3]; LANES] = std::array::from_fn(|l| {
                let truth = check.truth_at(model_texels[l]);
                [0, 1, 2].map(|c| 0.5 * truth[c] - 0.5 * e64[c])
            });
            for (l, (observed, allowed)) in checked(&check, &model_texels, form, &bad)
                .into_iter()
                .enumerate()
            {
                let truth = check.truth_at(model_texels[l]);
                // 1e-9 rad: the f64 rounding of the two angles, far below any bound.
                if angle(bad[l], truth) > 2.0 * allowed + 1e-9 {
                    wrong += 1;
                    flagged += usize::from(observed > allowed);
                }
            }
        }
    }
    println!("directions: {judged} lanes within; the wrong R beyond twice the bound at {wrong}, flagged at {flagged}");
    assert_eq!(
        flagged, wrong,
        "every R beyond the bound by the test's angle is flagged"
    );
    assert!(
        wrong > judged / 2,
        "the wrong R is wrong at {wrong} of {judged} lanes"
    );
}

#[test]
fn the_inputs_that_fix_r_are_held_to_the_defined_direction() {
    let mut rng = fastrand::Rng::with_seed(3);
    let scene = fixtures::scene(&mut rng, Technique::Reflect);
    let texel = scene.stage0.texel(0, 0);
    let format = scene.program.normal_format;
    let form = scene.program.reflect_form;
    let rows = [[0.5, 0.25, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.5]];
    // E = 0: every formulation gives 0 or NaN, which the guard turns into -Z, exactly.
    let check = DirectionCheck::new(format, rows, [0.0; 3], Conversion::Strict);
    assert_eq!(check.check(texel, form, [0.0, 0.0, -1.0]), (0.0, 0.0));
    let (observed, allowed) = check.check(texel, form, [0.0, 0.001, -1.0]);
    assert!(observed > allowed, "{observed} {allowed}");
    // Zero rows: N' = 0, so R = -E, within E's own interpolation (fp32 rounding of E, some
    // 1e-7 rad, under 1e-6).
    let e = [0.25, -0.5, 1.0];
    let check = DirectionCheck::new(format, [[0.0; 3]; 3], e, Conversion::Strict);
    let (observed, allowed) = check.check(texel, form, [-0.25, 0.5, -1.0]);
    assert!(
        observed <= allowed && allowed < 1e-6,
        "{observed} {allowed}"
    );
    let (observed, allowed) = check.check(texel, form, [0.25, -0.5, 1.0]);
    assert!(observed > allowed, "+E is not -E: {observed} {allowed}");
}
