//! GPU against the CPU model, on whatever device the loader gives (lavapipe here and in CI).
//! Every test runs with VK_LAYER_KHRONOS_validation and fails on any message; a missing layer,
//! loader or device fails the test, it never skips.

use reflectbump::program::Technique;
use reflectbump::scene::{NormalTransform, Scene, SceneKind};
use reflectbump::texture::NormalFormat;
use reflectbump::vk::{Context, ContextOptions};
use reflectbump::{check, model_frame, render, Prepared};

const SIZE: u32 = 256;

fn context() -> Context {
    match Context::new(&ContextOptions {
        validation: true,
        device: None,
        verbose: false,
    }) {
        Ok(ctx) => ctx,
        Err(e) => panic!("a Vulkan device with the validation layer is required: {e:#}"),
    }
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
    let scenes: Vec<Scene> = reflectbump::conformance_scenes(SIZE, SIZE)
        .into_iter()
        .filter(|s| s.technique == technique)
        .collect();
    assert!(!scenes.is_empty());
    for scene in scenes {
        let outcome = reflectbump::run_case(&ctx, &scene).expect("case runs");
        let c = &outcome.comparison;
        println!(
            "{}: max_err {} failed {} candidate_accepted {} corner {} gpu_ms {:.3}",
            outcome.name,
            c.max_error,
            c.failed,
            c.candidate_accepted,
            c.any_accepted,
            outcome.gpu_ms
        );
        assert!(
            c.passed(),
            "{}: {} pixels fail, first at {:?}",
            outcome.name,
            c.failed,
            c.first_failure
        );
        let prepared = Prepared::new(&scene);
        assert!(
            covered_pixels(&prepared, &ctx) > (SIZE * SIZE / 10) as usize,
            "{}",
            outcome.name
        );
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
        let truth = Prepared::new(&scene);
        let wrong = Prepared::new(&Scene {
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
        let truth = Prepared::new(&scene);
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
    let truth = Prepared::new(&scene);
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
