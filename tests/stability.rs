//! Numerical stability: probes, per-stage bounds, sweeps, hard cases, formulations.

use crate::common;
use common::context;

use proptest::prelude::*;
use reflectbump::conform::{self, CaseKind, Status};
use reflectbump::model::interval::{self, Iv, FP16, FP32};
use reflectbump::program::{ReflectForm, Technique};
use reflectbump::scene::{NormalTransform, Scene, SceneKind};
use reflectbump::stability::{self, Hard};
use reflectbump::texture::NormalFormat;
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

#[test]
fn every_hard_case_passes_in_every_formulation() {
    let ctx = context();
    for case in conform::case_tree(64, 64)
        .into_iter()
        .filter(|c| c.name.starts_with("hard."))
    {
        let r = conform::run_case(&ctx, &case, None, "reflectbump conform");
        println!("{}: {:?} {}", case.name, r.status, r.detail);
        assert!(
            r.status.is_success(),
            "{}: {:?} {}",
            case.name,
            r.status,
            r.detail
        );
        assert_eq!(r.non_finite, 0, "{}", case.name);
    }
    assert_eq!(ctx.message_count(), 0);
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
                let s = stability::run_grid(&ctx, texels, format, form, inputs).unwrap();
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
            let s = stability::run_grid(&ctx, texels, format, ReflectForm::Fp16, inputs).unwrap();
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
    // lavapipe breaks ties z > y > x, as Vulkan recommends.
    if ctx.info.name.contains("llvmpipe") {
        assert!(ties[3].chosen.contains(&4), "{:?}", ties[3]);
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
