//! The pixel comparator (src/compare.rs) on images built by hand: its verdict, its figures and
//! where it says the failure is. Each assertion here was found missing by cargo-mutants
//! (docs/conformance.md, "Mutation testing of the verdict's modules") or guards a figure a
//! report prints.

use model::Expect;
use reflectbump::compare::{compare, OUTPUT_ROUNDING};

#[test]
fn comparator_fails_on_a_known_bad_image() {
    let (w, h) = (8u32, 8u32);
    let reference: Vec<u8> = (0..w * h)
        .flat_map(|i| [i as u8 * 3, 100, 200, 255])
        .collect();
    // Within one step everywhere: passes without candidates.
    let mut close = reference.clone();
    close[0] += 1;
    let c = compare(&close, &reference, w, h, OUTPUT_ROUNDING, |_, _| vec![]);
    assert!(c.passed() && c.candidate_accepted == 0);
    // The figures: the largest step, and the mean step over all 64 pixels.
    assert_eq!((c.max_error, c.mean_error), (1, 1.0 / 64.0));
    // Two steps off at one pixel, no candidate: that pixel fails.
    let mut bad = reference.clone();
    bad[4 * 9 + 1] += 2;
    let c = compare(&bad, &reference, w, h, OUTPUT_ROUNDING, |_, _| vec![]);
    assert_eq!((c.failed, c.first_failure), (1, Some((1, 1))));
    assert!(!c.passed(), "a failing pixel fails the image");
    // Failures in two row bands (the comparator's parallel work units are two rows): the
    // first is the earlier in row order, whichever band finishes first.
    let mut two = bad.clone();
    two[4 * (6 * 8 + 5) + 2] += 2;
    let c = compare(&two, &reference, w, h, OUTPUT_ROUNDING, |_, _| vec![]);
    assert_eq!((c.failed, c.first_failure), (2, Some((1, 1))));
    assert_eq!(&c.mask[4 * 9..4 * 9 + 4], &[255, 0, 0, 255]);
    // A candidate range that contains the pixel accepts it; one that does not, does not.
    let around = |v: f64| Expect::Range {
        lo: [v; 4],
        hi: [v; 4],
    };
    let g = 102.0 / 255.0;
    let base = f64::from(reference[4 * 9]) / 255.0;
    let c = compare(&bad, &reference, w, h, OUTPUT_ROUNDING, |_, _| {
        vec![Expect::Range {
            lo: [base, g, 200.0 / 255.0, 1.0],
            hi: [base, g, 200.0 / 255.0, 1.0],
        }]
    });
    assert!(c.passed() && c.candidate_accepted == 1);
    let c = compare(&bad, &reference, w, h, OUTPUT_ROUNDING, |_, _| {
        vec![around(0.0)]
    });
    assert!(c.failed == 1 && !c.passed());
    // Where anything is allowed (an exact cube corner), the pixel is accepted and counted as
    // such: the `corner` figure of a result line.
    let c = compare(&bad, &reference, w, h, OUTPUT_ROUNDING, |_, _| {
        vec![Expect::Any]
    });
    assert!(c.passed());
    assert_eq!((c.candidate_accepted, c.any_accepted), (1, 1));
    assert_eq!((c.max_error, c.mean_error), (2, 2.0 / 64.0));
}

/// `--reduce` crops around the deepest failing pixel: a lone failure first in scan order (a
/// silhouette pixel) loses to the centre of a failing block.
#[test]
fn the_deepest_failure_is_inside_a_failing_block() {
    let (w, h) = (12u32, 8u32);
    let mut mask = vec![0u8; (w * h * 4) as usize];
    let mut fail = |x: u32, y: u32| {
        let at = ((y * w + x) * 4) as usize;
        mask[at..at + 4].copy_from_slice(&[255, 0, 0, 255]);
    };
    fail(0, 0);
    for y in 3..6 {
        for x in 6..9 {
            fail(x, y);
        }
    }
    let c = reflectbump::compare::Comparison {
        width: w,
        height: h,
        mask,
        ..Default::default()
    };
    assert_eq!(c.deepest_failure(), Some((7, 4)));
    let none = reflectbump::compare::Comparison {
        width: w,
        height: h,
        mask: vec![0; (w * h * 4) as usize],
        ..Default::default()
    };
    assert_eq!(none.deepest_failure(), None);
}
