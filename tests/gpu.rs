//! GPU against the CPU model, on whatever device the loader gives (lavapipe here and in CI).
//! Every test runs with VK_LAYER_KHRONOS_validation and fails on any message; a missing layer,
//! loader or device fails the test, it never skips.

use crate::common;
use common::context;

use model::program::Technique;
use model::texture::NormalFormat;
use reflectbump::conform::{self, Case, CaseKind, Status};
use reflectbump::scene::{NormalTransform, Scene, SceneKind};
use reflectbump::vk::Context;
use reflectbump::{check, model_frame, render, Prepared};

const SIZE: u32 = 256;

fn prepare(scene: &Scene) -> Prepared {
    Prepared::new(scene).expect("built-in scenes prepare")
}

fn assert_no_messages(ctx: &Context) {
    assert_eq!(
        ctx.message_count(),
        0,
        "validation layer messages (printed above)"
    );
}

fn covered_pixels(p: &Prepared, ctx: &Context) -> usize {
    let model = model_frame(p, &ctx.info);
    (0..SIZE)
        .flat_map(|y| (0..SIZE).map(move |x| (x, y)))
        .filter(|&(x, y)| model.stages_at(x, y).is_some())
        .count()
}

/// Every built-in scene of `technique` (both normal formats where it has them) matches the
/// model, and the object covers a good part of the frame.
fn passes(technique: Technique) {
    let ctx = context();
    // The conformance tree's LINEAR single-level scene cases of this technique (tests/mipmaps.rs
    // runs the mip-mapped ones), through the pipeline
    // `conform` runs: colours against the model, the probe variant's colours against the
    // plain program's, every probed stage within its bound.
    let cases: Vec<Case> = conform::scene_cases(SIZE, SIZE)
        .into_iter()
        .filter(|c| {
            c.scene().is_some_and(|s| {
                s.technique == technique && s.filter == model::TextureFilter::Linear && !s.mipmaps
            })
        })
        .collect();
    assert!(!cases.is_empty());
    for case in &cases {
        let r = conform::run_case(&ctx, case, None, "reflectbump conform");
        println!("{}", r.line());
        assert_eq!(r.status, Status::Pass, "{}", r.line());
        // The pixels the case checked a probed stage at (coverage certain): the case's own
        // figure, so the model is not built a second time.
        let checked = r.stages.iter().map(|s| s.checked).max().unwrap_or(0);
        assert!(checked > (SIZE * SIZE / 10) as usize, "{}", case.name);
    }
    assert_no_messages(&ctx);
}

#[test]
fn reflect_matches_model() {
    passes(Technique::Reflect);
}

#[test]
fn per_vertex_matches_model() {
    passes(Technique::PerVertex);
}

#[test]
fn offset_matches_model() {
    passes(Technique::Offset);
}

#[test]
fn offset_scale_matches_model() {
    passes(Technique::OffsetScale);
}

#[test]
fn dot_texture_2d_matches_model() {
    passes(Technique::DotTexture2d);
}

/// Renders `gpu` on the device and judges it against the model of `truth`; returns the number of
/// failing pixels and the number of covered pixels.
fn failures_against(ctx: &Context, truth: &Prepared, gpu: &Prepared) -> (usize, usize) {
    let frame = render(ctx, gpu).expect("render");
    let model = model_frame(truth, &ctx.info);
    let c = check(&model, &frame);
    (c.failed, covered_pixels(truth, ctx))
}

/// A wrong render must fail on a substantial share of the object, not on a stray pixel.
fn assert_caught(what: &str, failed: usize, covered: usize) {
    println!("{what}: {failed} of {covered} covered pixels fail");
    assert!(
        failed * 20 > covered,
        "{what}: only {failed} of {covered} pixels fail"
    );
}

#[test]
fn modelview_instead_of_inverse_transpose_fails() {
    let ctx = context();
    for kind in [SceneKind::Quad, SceneKind::Sphere, SceneKind::Torus] {
        let scene = Scene::preset(kind, NormalFormat::Hilo16, SIZE, SIZE);
        let scale = scene.placement.scale;
        assert_ne!(
            scale.min_element(),
            scale.max_element(),
            "needs a non-uniform scale"
        );
        let truth = prepare(&scene);
        let wrong = prepare(&Scene {
            normal_transform: NormalTransform::Modelview,
            ..scene
        });
        let (failed, covered) = failures_against(&ctx, &truth, &wrong);
        assert_caught(
            &format!("{} with M instead of M^-T", kind.name()),
            failed,
            covered,
        );
    }
    assert_no_messages(&ctx);
}

#[test]
fn swapped_texel_matrix_rows_fail() {
    let ctx = context();
    for kind in [SceneKind::Quad, SceneKind::Torus] {
        let scene = Scene::preset(kind, NormalFormat::Rgb8, SIZE, SIZE);
        let truth = prepare(&scene);
        let mut wrong = truth.clone();
        // Rows 1 and 2 of the texel matrix change places; the eye vector (q) stays.
        for v in &mut wrong.vertices {
            let (a, b) = (v.tc[1], v.tc[2]);
            v.tc[1] = [b[0], b[1], b[2], a[3]];
            v.tc[2] = [a[0], a[1], a[2], b[3]];
        }
        let (failed, covered) = failures_against(&ctx, &truth, &wrong);
        assert_caught(
            &format!("{} with rows 1 and 2 swapped", kind.name()),
            failed,
            covered,
        );
    }
    assert_no_messages(&ctx);
}

#[test]
fn mis_oriented_cube_face_fails() {
    let ctx = context();
    let scene = Scene::preset(SceneKind::Torus, NormalFormat::Hilo16, SIZE, SIZE);
    let truth = prepare(&scene);
    // Mirror (in s) the face that the reflection hits most, as a loader with a wrong face
    // orientation would.
    let model = model_frame(&truth, &ctx.info);
    let mut hits = [0usize; 6];
    let mut covered = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            if let Some(v) = model.stages_at(x, y) {
                hits[v.face] += 1;
                covered += 1;
            }
        }
    }
    let face = (0..6).max_by_key(|&f| hits[f]).expect("six faces");
    let mut wrong = truth.clone();
    let cube = truth.cube.as_ref().expect("reflect uses a cube");
    let n = cube.size as usize;
    let mirrored: Vec<u8> = (0..n * n)
        .flat_map(|i| {
            let (x, y) = (i % n, i / n);
            let at = (y * n + (n - 1 - x)) * 4;
            cube.faces[face][at..at + 4].to_vec()
        })
        .collect();
    wrong.cube.as_mut().expect("cloned cube").faces[face] = mirrored;
    let frame = render(&ctx, &wrong).expect("render");
    let failed = check(&model, &frame).failed;
    // Only the pixels that see this face can fail.
    assert_caught(
        &format!("face {face} mirrored"),
        failed,
        hits[face].min(covered),
    );
    assert_no_messages(&ctx);
}

#[test]
fn validation_messages_are_counted() {
    // The counter that every test relies on must see a real validation error: a buffer of size
    // 0 breaks VUID-VkBufferCreateInfo-size-00912.
    let ctx = context();
    let info = ash::vk::BufferCreateInfo::default()
        .size(0)
        .usage(ash::vk::BufferUsageFlags::TRANSFER_DST);
    if let Ok(buffer) = unsafe { ctx.device.create_buffer(&info, None) } {
        unsafe { ctx.device.destroy_buffer(buffer, None) };
    }
    assert!(
        ctx.message_count() > 0,
        "the validation layer reported nothing"
    );
}

#[test]
fn transposed_offset_matrix_fails() {
    // An asymmetric A (a rotation by 30 degrees, scaled): A^T is the rotation by -30 degrees,
    // which a driver that read OFFSET_TEXTURE_MATRIX_NV row-major would apply.
    let ctx = context();
    for kind in [SceneKind::Quad, SceneKind::Sphere] {
        let mut scene =
            Scene::new(kind, Technique::Offset, NormalFormat::Rgb8, SIZE, SIZE).unwrap();
        scene.offset_matrix.rotate_degrees = 30.0;
        let [_, a2, a3, _] = scene.offset_matrix.column_major();
        assert!((a2 - a3).abs() > 0.2, "the matrix must be asymmetric");
        let truth = prepare(&scene);
        let case = Case {
            name: conform::case_name(&scene),
            kind: CaseKind::Scene(Box::new(scene.clone())),
        };
        let r = conform::run_case(&ctx, &case, None, "reflectbump conform");
        assert_eq!(r.status, Status::Pass, "{}", r.line());
        let mut transposed = scene.clone();
        transposed.offset_matrix.rotate_degrees = -30.0;
        let (failed, covered) = failures_against(&ctx, &truth, &prepare(&transposed));
        assert_caught(
            &format!("{} with A transposed", kind.name()),
            failed,
            covered,
        );
    }
    assert_no_messages(&ctx);
}

#[test]
fn wrong_offset_scale_fails() {
    let ctx = context();
    let scene = Scene::new(
        SceneKind::Torus,
        Technique::OffsetScale,
        NormalFormat::Rgb8,
        SIZE,
        SIZE,
    )
    .unwrap();
    let truth = prepare(&scene);
    let wrong = prepare(&Scene {
        mag_scale: 0.5,
        ..scene
    });
    let (failed, covered) = failures_against(&ctx, &truth, &wrong);
    assert_caught("offset-scale with half the MAG scale", failed, covered);
    assert_no_messages(&ctx);
}

#[test]
fn transposed_per_vertex_matrix_fails() {
    let ctx = context();
    let scene = Scene::new(
        SceneKind::Torus,
        Technique::DotTexture2d,
        NormalFormat::Rgb8,
        SIZE,
        SIZE,
    )
    .unwrap();
    let truth = prepare(&scene);
    let mut wrong = truth.clone();
    // (M00, M01, s) and (M10, M11, t): swap M01 and M10.
    for v in &mut wrong.vertices {
        (v.tc[1][1], v.tc[2][0]) = (v.tc[2][0], v.tc[1][1]);
    }
    let (failed, covered) = failures_against(&ctx, &truth, &wrong);
    assert_caught("dot-texture-2d with M transposed", failed, covered);
    assert_no_messages(&ctx);
}

#[test]
fn bumps_cannot_appear_in_per_vertex_reflection() {
    // The paper's point: per-vertex reflection mapping reads no normal map, so the large bump
    // scale changes nothing, while the true reflective program changes on most pixels.
    use reflectbump::scene::BumpScale;
    let ctx = context();
    let differing = |technique| {
        let scene = Scene::new(
            SceneKind::Torus,
            technique,
            NormalFormat::Hilo16,
            SIZE,
            SIZE,
        )
        .unwrap();
        let normal = render(&ctx, &prepare(&scene)).unwrap();
        let large = render(
            &ctx,
            &prepare(&Scene {
                bump: BumpScale::Large,
                ..scene
            }),
        )
        .unwrap();
        normal
            .rgba
            .chunks(4)
            .zip(large.rgba.chunks(4))
            .filter(|(a, b)| a != b)
            .count()
    };
    assert_eq!(differing(Technique::PerVertex), 0);
    assert!(differing(Technique::Reflect) > (SIZE * SIZE / 8) as usize);
    assert_no_messages(&ctx);
}

#[test]
fn constant_matrix_lets_mountains_poke_in() {
    use reflectbump::gallery::constant_vs_per_vertex;
    let ctx = context();
    for kind in [SceneKind::Sphere, SceneKind::Torus] {
        let scene = Scene::new(kind, Technique::Offset, NormalFormat::Rgb8, SIZE, SIZE).unwrap();
        let (e, _) = constant_vs_per_vertex(&ctx, &scene).unwrap();
        println!(
            "{}: constant vs per-vertex lookup {:.2} texels mean, colour {:.2}",
            kind.name(),
            e.coord_mean_texels,
            e.mean
        );
        // On a curved object the tangent frame turns away from the screen's axes: the constant
        // matrix sends the lookups several texels astray on average.
        assert!(e.coord_mean_texels > 2.0, "{}: {e:?}", kind.name());
        // Control: without bumps (ds = dt = 0) the matrix multiplies zero, so both agree.
        let flat = Scene {
            bump: reflectbump::scene::BumpScale::Flat,
            ..scene.clone()
        };
        let (control, _) = constant_vs_per_vertex(&ctx, &flat).unwrap();
        assert!(control.coord_mean_texels < 0.01, "{control:?}");
        assert!(control.max <= 1, "{control:?}");
    }
    assert_no_messages(&ctx);
}

#[test]
fn rotation_turns_the_dimple_into_a_vortex() {
    use reflectbump::gallery::{constant_vs_per_vertex, rotated_quad};
    let ctx = context();
    let errors: Vec<f64> = [0.0, 30.0, 60.0, 90.0, 180.0]
        .iter()
        .map(|&deg| {
            constant_vs_per_vertex(&ctx, &rotated_quad(deg, SIZE))
                .unwrap()
                .0
                .coord_mean_texels
        })
        .collect();
    println!("lookup error by rotation: {errors:?}");
    // Face-on and unrotated, the per-vertex matrix is the constant one.
    assert!(errors[0] < 0.01, "{errors:?}");
    // Then the error grows with the angle (as 2 sin(angle/2) for a pure rotation).
    assert!(errors.windows(2).all(|w| w[1] > w[0]), "{errors:?}");
    let ratio = errors[4] / errors[2];
    assert!((ratio - 2.0).abs() < 0.3, "180 vs 60 degrees: {ratio}");
    assert_no_messages(&ctx);
}
