//! The verdict code shown failing on known-bad input: the comparator's figures and failing
//! pixel on an image with planted errors, and λ's interval tight enough to exclude a level off.
//! The adversary (tests/adversary) shows the bounds hold a conformant driver; these show the
//! figures a driver engineer reads are the ones the image has.

use texture_shader_model::compare::{compare, Comparison, Tolerance};
use texture_shader_model::interval::Iv;
use texture_shader_model::lod;
use texture_shader_model::Expect;

const TOL: Tolerance = Tolerance {
    lsb: 1,
    reason: "the test's own: one step either way",
};

const W: u32 = 16;
const H: u32 = 12;

/// A grey W x H reference and a copy with `errors` (x, y, steps) added to its red channel.
fn images(errors: &[(u32, u32, u8)]) -> (Vec<u8>, Vec<u8>) {
    let reference: Vec<u8> = (0..W * H).flat_map(|_| [100, 100, 100, 255]).collect();
    let mut result = reference.clone();
    for &(x, y, steps) in errors {
        result[((y * W + x) * 4) as usize] += steps;
    }
    (result, reference)
}

fn mask_at(c: &Comparison, x: u32, y: u32) -> [u8; 4] {
    let at = ((y * W + x) * 4) as usize;
    c.mask[at..at + 4].try_into().unwrap()
}

#[test]
fn a_matching_image_passes_with_zero_figures() {
    let (result, reference) = images(&[(3, 4, 1)]);
    let c = compare(&result, &reference, W, H, TOL, |_, _| Vec::new());
    assert!(c.passed());
    assert_eq!((c.max_error, c.failed, c.candidate_accepted), (1, 0, 0));
    assert_eq!(c.mean_error, 1.0 / f64::from(W * H));
    assert_eq!((c.first_failure, c.deepest_failure()), (None, None));
    assert_eq!(mask_at(&c, 3, 4), [0, 255, 0, 255]);
}

#[test]
fn planted_errors_give_their_count_mean_first_and_deepest_pixel() {
    // A lone failure at (1, 0), first in row order; a 3 x 3 block around (9, 6), whose centre
    // has the most failing neighbours; one pixel a candidate accepts and one left open.
    let mut errors = vec![(1, 0, 5)];
    errors.extend((8..11).flat_map(|x| (5..8).map(move |y| (x, y, 7))));
    errors.extend([(14, 2, 20), (2, 10, 30)]);
    let (result, reference) = images(&errors);
    let candidates = |x, y| match (x, y) {
        (14, 2) => vec![Expect::Range {
            lo: [0.45, 0.38, 0.38, 1.0],
            hi: [0.48, 0.40, 0.40, 1.0],
        }],
        (2, 10) => vec![Expect::Any],
        _ => vec![Expect::Range {
            lo: [0.39; 4],
            hi: [0.39, 0.39, 0.39, 1.0],
        }],
    };
    let c = compare(&result, &reference, W, H, TOL, candidates);
    assert!(!c.passed());
    assert_eq!((c.failed, c.candidate_accepted, c.any_accepted), (10, 2, 1));
    assert_eq!(c.max_error, 30);
    let sum = 5 + 9 * 7 + 20 + 30;
    assert_eq!(c.mean_error, f64::from(sum) / f64::from(W * H));
    assert_eq!(c.first_failure, Some((1, 0)));
    assert_eq!(c.deepest_failure(), Some((9, 6)));
    assert_eq!(mask_at(&c, 1, 0), [255, 0, 0, 255]);
    assert_eq!(mask_at(&c, 14, 2), [255, 255, 0, 255]);
    assert_eq!(mask_at(&c, 2, 10), [0, 0, 255, 255]);
}

/// λ at a uniform scale of 2^k texels per pixel along both axes, every other component zero.
fn lambda_at(k: i32, bits: u32) -> Iv {
    let d = Iv::point(2f64.powi(k) / 256.0);
    let zero = Iv::point(0.0);
    lod::lambda_2d([d, zero], [zero, d], 256, 256, bits)
}

#[test]
fn lambda_holds_log2_rho_within_the_scale_factor_freedom_and_no_more() {
    for k in [-3, 0, 2, 5] {
        let l = lambda_at(k, 4);
        let slack = 2f64.powi(-4);
        // "Scale Factor Operation": max(|mux|, |mvx|) <= ρx <= √2 (|mux| + |mvx|): here
        // 2^k <= ρ <= √2 2^k, so λ in [k, k + 1/2], widened by 2^-mipmapPrecisionBits.
        let (lo, hi) = (f64::from(k) - slack, f64::from(k) + 0.5 + slack);
        // 1e-6: the derivatives' fp32 outward rounding (2^-24 relative) moves log2 by some
        // 1e-7; a scale-factor bound mis-stated moves it by 1/2 or more.
        assert!(
            (l.lo - lo).abs() < 1e-6 && (l.hi - hi).abs() < 1e-6,
            "2^{k}: λ {l:?}, the spec's [{lo}, {hi}]"
        );
        // A driver a level off (a LOD bias of ±1) is outside.
        assert!(!l.contains(f64::from(k) + 1.0) && !l.contains(f64::from(k) - 1.0));
    }
}

#[test]
fn lambda_of_zero_derivatives_is_minus_infinity_and_of_unbounded_ones_reaches_infinity() {
    let zero = Iv::point(0.0);
    let l = lod::lambda_2d([zero; 2], [zero; 2], 64, 64, 6);
    // 0 x 64 rounded outward in fp32 reaches the denormals (a driver may keep one): λ far
    // below any level, magnification either way.
    assert!(l.lo == f64::NEG_INFINITY && l.hi < -100.0, "{l:?}");
    let l = lod::lambda_2d([Iv::EVERYTHING, zero], [zero; 2], 64, 64, 6);
    assert_eq!((l.lo, l.hi), (f64::NEG_INFINITY, f64::INFINITY));
    // A texel-space derivative with an unknown end (NaN) bounds nothing, whichever end.
    for d in [
        Iv {
            lo: f64::NAN,
            hi: 0.5,
        },
        Iv {
            lo: 0.25,
            hi: f64::NAN,
        },
    ] {
        let l = lod::lambda([d, zero], [zero, d], 6);
        assert_eq!((l.lo, l.hi), (f64::NEG_INFINITY, f64::INFINITY), "{d:?}");
    }
}

/// The model's guard is the programs' (glsl/include/texture_shader.glsl): a zero or non-finite
/// R becomes -E, and -Z where E is zero too, in every formulation.
#[test]
fn the_guard_gives_minus_e_then_minus_z() {
    use texture_shader_model::program::ReflectForm;
    use texture_shader_model::stages::reflect_by_form;
    let e = [0.25f32, -0.5, 1.0];
    for form in [
        ReflectForm::Division,
        ReflectForm::Normalize,
        ReflectForm::DivisionFree,
        ReflectForm::Fp16,
    ] {
        assert_eq!(
            reflect_by_form(form, [0.0; 3], e),
            [-0.25, 0.5, -1.0],
            "{form:?}"
        );
        assert_eq!(
            reflect_by_form(form, [0.0; 3], [0.0; 3]),
            [0.0, 0.0, -1.0],
            "{form:?}"
        );
        let n = [0.0, 0.0, 1.0];
        assert_eq!(
            reflect_by_form(form, n, [0.0; 3]),
            [0.0, 0.0, -1.0],
            "{form:?}"
        );
    }
}

/// A cube footprint's colour range is its texels' least and greatest byte, no wider, and only
/// a footprint that reaches a corner is unconstrained ("Cube Map Edge Handling").
#[test]
fn a_cube_footprint_range_is_its_texels_and_a_corner_only_at_a_corner() {
    use texture_shader_model::sample::cube_range;
    use texture_shader_model::texture::CubeMap;
    use texture_shader_model::Filter;
    let cube = CubeMap::procedural(16);
    // NEAREST over s in [0.3, 0.45], t in [0.5, 0.6] on +Y: texels 4..=7 x 8..=9.
    let (lo, hi, corner) = cube_range(&cube, 2, [0.3, 0.45], [0.5, 0.6], Filter::Nearest);
    let mut want = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    for j in 8..=9 {
        for texel in cube.row(2, j, 4..8).chunks_exact(4) {
            for (c, &byte) in texel.iter().enumerate() {
                let v = f64::from(byte) / 255.0;
                want.0[c] = want.0[c].min(v);
                want.1[c] = want.1[c].max(v);
            }
        }
    }
    assert_eq!((lo, hi, corner), (want.0, want.1, false));
    assert!(
        (0..3).any(|c| hi[c] > lo[c]),
        "a footprint of one colour tests nothing"
    );
    // LINEAR at the face's corner reads past two edges at once: the corner texel.
    let (_, _, corner) = cube_range(&cube, 2, [0.0, 0.01], [0.0, 0.01], Filter::Linear);
    assert!(corner);
    // LINEAR across one edge only reads the neighbouring face, no corner.
    let (_, _, corner) = cube_range(&cube, 2, [0.0, 0.01], [0.5, 0.6], Filter::Linear);
    assert!(!corner);
}
