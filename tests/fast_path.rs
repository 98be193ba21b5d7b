//! The reference image's fast path (the model's `fast`) against `shade::<f32>`, the mirror that
//! keeps every stage value: every built-in scene, technique and normal format, each
//! formulation, both filters and every addressing mode.
//!
//! The two differ by design in one place: the mirror samples in f64, the fast path in f32 as
//! the GPU does. A filtered value then moves by a few f32 ULPs, so an 8-bit channel may round
//! the other way where it lies within that of a half step: one step, on few pixels.

use model::program::{ReflectForm, Technique};
use model::texture::{Address, NormalFormat};
use model::{Filter, Precision};
use reflectbump::scene::{Scene, SceneKind};

/// Pixels whose largest channel difference is 1, and whether any is more.
fn differences(a: &[u8], b: &[u8]) -> (usize, u8) {
    let mut off_by_one = 0;
    let mut worst = 0;
    for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = p
            .iter()
            .zip(q)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        off_by_one += usize::from(d == 1);
        worst = worst.max(d);
    }
    (off_by_one, worst)
}

/// One step, but fp16 rounds R to 11 bits: an input one f32 ULP away can move R by one fp16
/// ULP (2^-11 relative), which moves a face coordinate by up to size / 2048 texels, and a
/// filtered colour by that fraction of a texel-to-texel jump (255 steps at most).
fn worst_allowed(scene: &Scene) -> u8 {
    if scene.reflect_form == ReflectForm::Fp16 {
        (255 * scene.cube_size).div_ceil(2048).max(1) as u8
    } else {
        1
    }
}

/// The fast path's image against the mirror's: at most `worst_allowed` steps on any channel,
/// and one step on at most 1% of the pixels. f32 against f64 sampling moves a channel across a
/// rounding boundary on few pixels (measured: at most 22 of 9216, 0.24%, on the torus); 1%
/// leaves room, and a wrong fast path differs on most pixels.
fn agreement(scene: &Scene, fast: &[u8], mirror: &[u8]) -> Result<(), String> {
    let (off, worst) = differences(fast, mirror);
    let pixels = (scene.width * scene.height) as usize;
    if worst > worst_allowed(scene) {
        return Err(format!("a channel differs by {worst} steps"));
    }
    if off * 100 > pixels {
        return Err(format!("{off} of {pixels} pixels differ by one step"));
    }
    Ok(())
}

fn check(scene: &Scene, what: &str) {
    let prepared = reflectbump::Prepared::new(scene).expect("a built-in scene prepares");
    let model = reflectbump::model_frame_with(&prepared, Precision::for_device(8, 8));
    let mirror = model.mirror_image();
    if let Err(e) = agreement(scene, &model.reference, &mirror) {
        panic!("{what}: {e}");
    }
}

fn scene(kind: SceneKind, technique: Technique, format: NormalFormat) -> Option<Scene> {
    Scene::new(kind, technique, format, 96, 96).ok()
}

#[test]
fn every_scene_technique_and_format_agrees_with_the_mirror() {
    let formats = [NormalFormat::Rgba16f].into_iter().chain(NormalFormat::ALL);
    let (mut checked, mut refused) = (0, 0);
    for format in formats {
        for &kind in &SceneKind::BUILT_IN {
            for &technique in Technique::NAMED {
                let what = format!("{kind:?} {technique:?} {format:?}");
                match Scene::new(kind, technique, format, 96, 96) {
                    Ok(s) => {
                        check(&s, &what);
                        checked += 1;
                    }
                    // The only combinations refused: a technique the scene does not take (the
                    // patch takes per-vertex and reflect), in every format.
                    Err(e) => {
                        assert!(!kind.techniques().contains(&technique), "{what}: {e:#}");
                        refused += 1;
                    }
                }
            }
        }
    }
    // Four formats (RGBA16F and the three of NormalFormat::ALL), four scenes, five
    // techniques; three of them refused on the patch.
    assert_eq!((checked, refused), (4 * 4 * 5 - 4 * 3, 4 * 3));
}

#[test]
fn every_formulation_filter_and_address_mode_agrees_with_the_mirror() {
    for &form in ReflectForm::NAMED {
        let mut s = scene(SceneKind::Torus, Technique::Reflect, NormalFormat::Hilo16).unwrap();
        s.reflect_form = form;
        check(&s, &format!("reflect {form:?}"));
    }
    for technique in [
        Technique::Reflect,
        Technique::Offset,
        Technique::DotTexture2d,
    ] {
        for address in [
            Address::Repeat,
            Address::ClampToEdge,
            Address::MirroredRepeat,
            Address::ClampToBorder,
        ] {
            for filter in [Filter::Nearest, Filter::Linear] {
                let mut s = scene(SceneKind::Quad, technique, NormalFormat::Rgb8).unwrap();
                s.filter = filter.into();
                s.sampling.stage0.address = Some(address);
                s.sampling.env.address = Some(address);
                check(&s, &format!("{technique:?} {address:?} {filter:?}"));
            }
        }
    }
}

#[test]
fn the_agreement_check_fails_on_a_wrong_image() {
    let s = scene(SceneKind::Torus, Technique::Reflect, NormalFormat::Hilo16).unwrap();
    let prepared = reflectbump::Prepared::new(&s).unwrap();
    let model = reflectbump::model_frame_with(&prepared, Precision::for_device(8, 8));
    let mirror = model.mirror_image();
    assert_eq!(agreement(&s, &model.reference, &mirror), Ok(()));
    // One step off on every channel passes the worst-channel bound but not the count; half
    // the range on one channel fails the worst-channel bound.
    let shifted: Vec<u8> = model.reference.iter().map(|c| c ^ 1).collect();
    let err = agreement(&s, &model.reference, &shifted).unwrap_err();
    assert!(err.contains("pixels differ by one step"), "{err}");
    let mut spot = model.reference.clone();
    spot[0] = model.reference[0].wrapping_add(128);
    let err = agreement(&s, &model.reference, &spot).unwrap_err();
    assert!(err.contains("differs by"), "{err}");
}

#[test]
fn the_lane_kernel_gives_the_per_fragment_kernels_bits() {
    let mut lanes = 0;
    for format in [
        NormalFormat::Hilo16,
        NormalFormat::Rgb8,
        NormalFormat::Hilo8,
    ] {
        for &form in ReflectForm::NAMED {
            for &kind in &SceneKind::BUILT_IN {
                let mut s = scene(kind, Technique::Reflect, format).unwrap();
                s.reflect_form = form;
                let prepared = reflectbump::Prepared::new(&s).unwrap();
                let model = reflectbump::model_frame_with(&prepared, Precision::for_device(8, 8));
                lanes += usize::from(model.on_lanes());
                assert!(
                    model.reference == model.scalar_image(),
                    "{kind:?} {format:?} {form:?}: the kernels differ"
                );
            }
        }
    }
    // HILO16 and RGB8 with the three fp32 formulations on the four scenes; HILO8 and fp16 run
    // on the per-fragment kernel.
    assert_eq!(lanes, 2 * 3 * 4);
}

#[test]
fn the_smallest_textures_agree_too() {
    // A 1x1 or 2x2 cube has every footprint on an edge, a 1x1 normal map repeats one texel:
    // the sizes `conform --reduce` shrinks a scene to.
    for (cube, normal) in [(1, 1), (2, 2), (1, 16), (4, 1)] {
        let mut s = scene(SceneKind::Quad, Technique::Reflect, NormalFormat::Hilo16).unwrap();
        (s.cube_size, s.normal_map_size) = (cube, normal);
        check(&s, &format!("cube {cube}, normal map {normal}"));
        let prepared = reflectbump::Prepared::new(&s).unwrap();
        let model = reflectbump::model_frame_with(&prepared, Precision::for_device(8, 8));
        assert!(model.on_lanes() && model.reference == model.scalar_image());
    }
}
