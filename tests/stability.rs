//! Numerical stability: probes, per-stage bounds, sweeps, hard cases, formulations.

use crate::common;
use common::context;

use model::interval::{self, Iv, FP16, FP32};
use model::program::{ReflectForm, Technique};
use model::texture::NormalFormat;
use proptest::prelude::*;
use reflectbump::conform::{self, CaseKind, Status};
use reflectbump::scene::{NormalTransform, Scene, SceneKind};
use reflectbump::stability::{self, Conversion, Hard};
use reflectbump::{model_frame, render, render_with_probes, Prepared};

#[test]
fn probe_mode_does_not_change_the_colours() {
    let ctx = context();
    for technique in Technique::NAMED.iter().copied() {
        let scene =
            Scene::new(SceneKind::Torus, technique, NormalFormat::Hilo16, 128, 128).unwrap();
        let p = Prepared::new(&scene).unwrap();
        let plain = render(&ctx, &p).unwrap();
        let probed = render_with_probes(&ctx, &p).unwrap();
        assert!(plain.probes.is_none() && probed.probes.is_some());
        assert!(
            plain.rgba == probed.rgba,
            "{}: probe mode changed the colours",
            technique.name()
        );
        let report = model_frame(&p, &ctx.info).check_probes(probed.probes.as_ref().unwrap());
        assert!(report.passed(), "{}: {report:?}", technique.name());
        assert!(report.stages.iter().all(|s| s.checked > 1000), "{report:?}");
    }
    assert_eq!(ctx.message_count(), 0);
}

/// A wrong texel matrix is caught at the DOT_PRODUCT stage, the first stage it touches.
#[test]
fn probes_name_the_first_stage_out_of_bounds() {
    let ctx = context();
    let scene = Scene::preset(SceneKind::Torus, NormalFormat::Hilo16, 128, 128);
    let truth = Prepared::new(&scene).unwrap();
    let wrong = Prepared::new(&Scene {
        normal_transform: NormalTransform::Modelview,
        ..scene.clone()
    })
    .unwrap();
    let mut swapped = truth.clone();
    for v in &mut swapped.vertices {
        let (a, b) = (v.tc[1], v.tc[2]);
        v.tc[1] = [b[0], b[1], b[2], a[3]];
        v.tc[2] = [a[0], a[1], a[2], b[3]];
    }
    let model = model_frame(&truth, &ctx.info);
    for (what, gpu) in [("M instead of M^-T", &wrong), ("rows swapped", &swapped)] {
        let frame = render_with_probes(&ctx, gpu).unwrap();
        let report = model.check_probes(frame.probes.as_ref().unwrap());
        let first = report
            .first_failing_stage()
            .unwrap_or_else(|| panic!("{what}: no stage fails"));
        assert_eq!(first.stage, "dots", "{what}: {report:?}");
        assert!(
            report.stage("operand").unwrap().max_ratio <= 1.0,
            "{what}: the texel itself is right"
        );
    }
    // A wrong eye vector is caught at the eye stage.
    let mut eye = truth.clone();
    for v in &mut eye.vertices {
        v.tc[1][3] *= 1.01;
    }
    let frame = render_with_probes(&ctx, &eye).unwrap();
    let report = model.check_probes(frame.probes.as_ref().unwrap());
    assert_eq!(
        report.first_failing_stage().map(|s| s.stage.as_str()),
        Some("eye"),
        "{report:?}"
    );
}

#[test]
fn sweeps_stay_within_their_bounds() {
    let ctx = context();
    for case in conform::case_tree(64, 64)
        .into_iter()
        .filter(|c| matches!(c.kind, CaseKind::Sweep(_)))
    {
        let start = std::time::Instant::now();
        let r = conform::run_case(&ctx, &case, None, "reflectbump conform");
        println!(
            "{}: {} ({:.1} s)",
            case.name,
            r.detail,
            start.elapsed().as_secs_f64()
        );
        assert_eq!(r.status, Status::Pass, "{}: {}", case.name, r.detail);
        assert_eq!(r.non_finite, 0);
        assert!(
            r.worst_stage_ratio() <= 1.0 && r.worst_stage_ratio() > 0.0,
            "{}",
            r.detail
        );
    }
    assert_eq!(ctx.message_count(), 0);
}

/// The status each hard case must have on a device: Pass, except that an fp16 formulation is
/// NotSupported, and only there, where the device lacks shaderFloat16. `is_success()` would
/// also take QualityWarning and Flake, and an fp16 case wrongly NotSupported.
fn hard_case_status(name: &str, shader_float16: bool) -> Status {
    match name.ends_with(".fp16") && !shader_float16 {
        true => Status::NotSupported,
        false => Status::Pass,
    }
}

#[test]
fn every_hard_case_passes_in_every_formulation() {
    let hard: Vec<_> = conform::case_tree(64, 64)
        .into_iter()
        .filter(|c| c.name.starts_with("hard."))
        .collect();
    let fp16 = hard.iter().filter(|c| c.name.ends_with(".fp16")).count();
    // 14 synthetic and mesh cases in four formulations, of which one is fp16.
    assert_eq!(fp16, Hard::ALL.len(), "the fp16 hard cases");
    let ctx = context();
    for case in &hard {
        let r = conform::run_case(&ctx, case, None, "reflectbump conform");
        println!("{}: {:?} {}", case.name, r.status, r.detail);
        let want = hard_case_status(&case.name, ctx.info.shader_float16);
        assert_eq!(r.status, want, "{}: {}", case.name, r.detail);
        assert_eq!(r.non_finite, 0, "{}", case.name);
    }
    assert_eq!(ctx.message_count(), 0);
    // Without the feature, exactly the fp16 cases turn NotSupported (they draw nothing, so
    // this costs no rendering).
    let without = common::context_without(&["shaderFloat16"]);
    for case in hard.iter().filter(|c| c.name.ends_with(".fp16")) {
        let r = conform::run_case(&without, case, None, "reflectbump conform");
        assert_eq!(
            r.status,
            hard_case_status(&case.name, false),
            "{}",
            case.name
        );
    }
    assert_eq!(without.message_count(), 0);
}

#[test]
fn degenerate_inputs_take_the_defined_directions() {
    let ctx = context();
    for (hard, what) in [
        (Hard::ZeroNormal, "N' = 0 gives -E"),
        (Hard::ZeroEye, "E = 0 gives -Z"),
    ] {
        for form in [
            ReflectForm::Division,
            ReflectForm::Normalize,
            ReflectForm::DivisionFree,
        ] {
            for (texels, format, inputs) in hard.grids() {
                let s = stability::run_grid(&ctx, texels, format, form, inputs, Conversion::Strict)
                    .unwrap();
                assert_eq!(s.non_finite, 0, "{what}");
                assert_eq!(s.max_angle, 0.0, "{what} ({}): {s:?}", form.name());
            }
        }
    }
}

/// fp16 arithmetic where the bound is fp32's must fail: the check can fail.
#[test]
fn fp16_fails_the_fp32_bound() {
    let ctx = context();
    if !ctx.info.shader_float16 {
        panic!("the device lacks shaderFloat16; lavapipe has it");
    }
    for hard in [Hard::Grazing, Hard::TinyNormal] {
        let mut worst = stability::GridStats::default();
        for (texels, format, inputs) in hard.grids() {
            let s = stability::run_grid(
                &ctx,
                texels,
                format,
                ReflectForm::Fp16,
                inputs,
                Conversion::Strict,
            )
            .unwrap();
            worst.max_ratio = worst.max_ratio.max(s.max_ratio);
            worst.max_ratio_fp32 = worst.max_ratio_fp32.max(s.max_ratio_fp32);
        }
        println!(
            "{}: fp16 bound ratio {:.3}, fp32 bound ratio {:.1}",
            hard.name(),
            worst.max_ratio,
            worst.max_ratio_fp32
        );
        assert!(worst.max_ratio <= 1.0, "fp16 within its own bound");
        assert!(worst.max_ratio_fp32 > 1.0, "fp16 must break the fp32 bound");
    }
}

#[test]
fn near_singular_modelview_stays_within_the_first_order_bound() {
    for (c, angle, bound) in stability::near_singular_modelview() {
        assert!(angle <= bound, "cond {c}: {angle} > {bound}");
    }
}

#[test]
fn cube_ties_pick_an_allowed_face() {
    let ctx = context();
    let ties = stability::cube_ties(&ctx).unwrap();
    for t in &ties {
        println!("{:?}: chose {:?} of {:?}", t.direction, t.chosen, t.allowed);
        assert!(t.accepted, "{t:?}");
    }
    // lavapipe breaks ties z > y > x, as Vulkan recommends; another device may break them
    // otherwise within the allowed faces, which is all the spec asks.
    if ctx.info.name.contains("llvmpipe") {
        assert!(ties[3].chosen.contains(&4), "{:?}", ties[3]);
    } else {
        eprintln!(
            "cube ties: {} is not llvmpipe; its tie order is not checked",
            ctx.info.name
        );
    }
}

fn f32_close(v: f32) -> f64 {
    f64::from(v)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Every interval operation encloses the f32 (and f16) result of the same operation.
    #[test]
    fn intervals_enclose_float_arithmetic(a in -1e4f32..1e4, b in -1e4f32..1e4, c in 1e-3f32..1e4) {
        let (ia, ib, ic) = (Iv::point(a.into()), Iv::point(b.into()), Iv::point(c.into()));
        prop_assert!(ia.add(ib, FP32).contains(f32_close(a + b)));
        prop_assert!(ia.sub(ib, FP32).contains(f32_close(a - b)));
        prop_assert!(ia.mul(ib, FP32).contains(f32_close(a * b)));
        prop_assert!(ia.div(ic, FP32).contains(f32_close(a / c)));
        prop_assert!(ic.sqrt_clamped(FP32).contains(f32_close(c.sqrt())));
        prop_assert!(ic.inverse_sqrt(FP32).contains(f32_close(1.0 / c.sqrt())));
        let d = interval::dot([ia, ib, ic], [ib, ic, ia], FP32);
        prop_assert!(d.contains(f32_close(a * b + b * c + c * a)));
        prop_assert!(d.contains(f32_close(c * a + (b * c + a * b))));
        let (ha, hb) = (half::f16::from_f32(a / 1e2), half::f16::from_f32(b / 1e2));
        let (fa, fb) = (Iv::point(ha.to_f64()), Iv::point(hb.to_f64()));
        prop_assert!(fa.mul(fb, FP16).contains((ha * hb).to_f64()));
        prop_assert!(fa.add(fb, FP16).contains((ha + hb).to_f64()));
    }
}

/// The sweeps' lane-wise check (`DirectionCheck::check_lanes`) is a second implementation of
/// `check`, so it must give `check`'s bits: every normal format and formulation, the inputs the
/// sweeps and hard cases use (scaled eyes and rows down to denormals, a zero eye, zero rows), on
/// random texels and the encodings' ends, with the GPU's R anywhere, zero and not finite.
#[test]
fn the_lane_wise_direction_check_gives_the_scalar_bits() {
    use model::direction::{DirectionCheck, LANES};
    use model::stages;
    let mut rng = fastrand::Rng::with_seed(7);
    let skewed = [[1.1, -0.3, 0.2], [0.4, 0.7, -0.5], [-0.2, 0.6, 1.3]];
    let eye = [0.2, 0.3, 1.0];
    let scaled = |k: f64, m: [[f64; 3]; 3]| m.map(|r| r.map(|c| c * k));
    let mut configs = vec![
        ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], eye),
        (skewed, [-0.5, 0.1, 2.0]),
        (skewed, [0.0; 3]),
        ([[0.0; 3]; 3], eye),
    ];
    for k in [1e-40, 1e-20, 1e20, 1e36] {
        configs.push((scaled(k, skewed), eye));
        configs.push((skewed, eye.map(|c| c * k)));
    }
    let ends = [-1.0, 0.0, 1.0, 127.0 / 255.0, 128.0 / 255.0, 1e-30];
    let texel = |rng: &mut fastrand::Rng, format: NormalFormat| -> [f64; 4] {
        let v = |rng: &mut fastrand::Rng| match format {
            _ if rng.u8(..8) == 0 => ends[rng.usize(..ends.len())],
            NormalFormat::Rgb8 => f64::from(rng.u8(..)) / 255.0,
            NormalFormat::Hilo8 => f64::from(rng.i8(-127..)) / 127.0,
            NormalFormat::Hilo16 => f64::from(rng.i16(-32767..)) / 32767.0,
            NormalFormat::Rgba16f => rng.f64() * 4.0 - 2.0,
        };
        [v(rng), v(rng), v(rng), 1.0]
    };
    let specials = [
        [0.0; 3],
        [f64::NAN, 0.0, 1.0],
        [f64::INFINITY, 1.0, 0.0],
        [0.0, 0.0, -1.0],
    ];
    let gpu = |rng: &mut fastrand::Rng| -> [f64; 3] {
        if rng.u8(..8) == 0 {
            specials[rng.usize(..specials.len())]
        } else {
            [0, 1, 2].map(|_| rng.f64() * 2.0 - 1.0)
        }
    };
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    let mut compared = 0;
    for format in [
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
        NormalFormat::Hilo16,
        NormalFormat::Rgba16f,
    ] {
        for &(rows, e) in &configs {
            let check = DirectionCheck::new(format, rows, e, Conversion::Strict);
            for form in [
                ReflectForm::Division,
                ReflectForm::Normalize,
                ReflectForm::DivisionFree,
                ReflectForm::Fp16,
            ] {
                for _ in 0..32 {
                    let texels: [[f64; 4]; LANES] =
                        std::array::from_fn(|_| texel(&mut rng, format));
                    // A quarter of the GPU's Rs are the truth scaled, where the cosine may
                    // round past 1 and only the clamp keeps the angle 0.
                    let g: [[f64; 3]; LANES] = std::array::from_fn(|l| {
                        if rng.u8(..4) > 0 {
                            return gpu(&mut rng);
                        }
                        let n = stages::decode_normal::<f64>(format, texels[l]);
                        let n_prime = rows.map(|r| r[0] * n[0] + r[1] * n[1] + r[2] * n[2]);
                        let k = rng.f64() * 3.0;
                        stages::reflect_by_form(ReflectForm::Division, n_prime, e).map(|c| c * k)
                    });
                    let lanes = check.check_lanes(&texels, form, &g);
                    for l in 0..LANES {
                        let scalar = check.check(texels[l], form, g[l]);
                        assert!(
                            same(lanes[l].0, scalar.0) && same(lanes[l].1, scalar.1),
                            "{format:?} {form:?} rows {rows:?} e {e:?} texel {:?} gpu {:?}: lanes {:?}, scalar {scalar:?}",
                            texels[l], g[l], lanes[l]
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 4 * configs.len() * 4 * 32 * LANES);
}

/// A texel's conversion slack: none in the Pass bound (only fp32's rounding of the exact
/// value), and in the relaxed retry the spec's 2^-16 relative plus one step of the format, no
/// more: a wider retry would turn Fails into QualityWarnings.
#[test]
fn texel_conversion_slack_is_the_spec_and_one_step() {
    use model::bounds::{converted_texel, TEXEL_CONVERSION_RELATIVE};
    let fp32_ulp = f64::from(f32::EPSILON) / 2.0;
    for format in NormalFormat::ALL {
        let step = format.texel_format().step();
        assert_eq!(Conversion::Strict.slack(format), (0.0, 0.0));
        assert_eq!(
            Conversion::Relaxed.slack(format),
            (TEXEL_CONVERSION_RELATIVE, step)
        );
        // 200/255 and -1/3 lie between fp32 values: the device's fp32 texel is one of them.
        for c in [0.5, -0.75, 1.0, 200.0 / 255.0, -1.0 / 3.0] {
            let strict = converted_texel(c, Conversion::Strict.slack(format));
            let fp32 = f64::from(c as f32);
            assert!(
                strict.lo <= c.min(fp32) && c.max(fp32) <= strict.hi,
                "{c}: {strict:?}"
            );
            // One fp32 rounding of |c| <= 1 each way, plus the smallest normal.
            assert!(strict.hi - strict.lo <= 4.0 * fp32_ulp, "{strict:?}");
            let relaxed = converted_texel(c, Conversion::Relaxed.slack(format));
            let reach = TEXEL_CONVERSION_RELATIVE * c.abs() + step;
            assert!(
                relaxed.lo <= c - reach && relaxed.hi >= c + reach,
                "{relaxed:?}"
            );
            assert!(
                relaxed.hi - relaxed.lo <= 2.0 * reach + 4.0 * fp32_ulp,
                "{relaxed:?}"
            );
        }
    }
}
