//! `conform --repeat N`: a case run N times must give the same images and the same verdict
//! and figures, bit for bit; a case that changes is a `Flake` (deqp-runner's word), and the
//! images of the two runs that differ are saved with the mask of the pixels that differ.

use std::path::Path;

use anyhow::Result;

use super::run::{run_once, Images};
use super::{Case, CaseResult, Status};
use crate::report;
use crate::vk::Context;

/// Runs `case` `repeat` times (at least once); the first run's result, or a Flake naming the
/// first run that differs from it and how.
pub fn run_repeated(
    ctx: &Context,
    case: &Case,
    out: Option<&Path>,
    rerun: &str,
    repeat: usize,
) -> CaseResult {
    let (first, first_images) = run_once(ctx, case, out, rerun);
    for run in 2..=repeat.max(1) {
        // Later runs leave no artefacts of their own: a Flake saves what differs below.
        let (again, images) = run_once(ctx, case, None, rerun);
        let Some(how) = difference(&first, first_images.as_ref(), &again, images.as_ref()) else {
            continue;
        };
        let mut flake = first.clone();
        flake.status = Status::Flake;
        flake.detail = format!(
            "run {run} of {repeat} differs from run 1: {how}; run 1: {} {}, run {run}: {} {}",
            first.status.name(),
            first.failing_stage,
            again.status.name(),
            again.failing_stage
        );
        if let (Some(out), Some(a), Some(b)) = (out, &first_images, &images) {
            if let Err(e) = save_flake_images(&out.join(&case.name).join("flake"), a, b, run) {
                flake
                    .detail
                    .push_str(&format!("; the images could not be saved: {e:#}"));
            }
        }
        return flake;
    }
    first
}

/// What differs between two runs, in words; `None` when they agree bit for bit. Timings are
/// left out: they differ on every run.
fn difference(
    a: &CaseResult,
    a_images: Option<&Images>,
    b: &CaseResult,
    b_images: Option<&Images>,
) -> Option<String> {
    let mut what = Vec::new();
    match (a_images, b_images) {
        (Some(x), Some(y)) if x != y => {
            let plain = differing_pixels(&x.plain, &y.plain);
            let probed = differing_pixels(&x.probed, &y.probed);
            what.push(format!(
                "{plain} pixels differ in the plain program's image, {probed} in the probe variant's"
            ));
        }
        (Some(_), None) | (None, Some(_)) => what.push("only one run drew".to_string()),
        _ => {}
    }
    if a.status != b.status || a.failing_stage != b.failing_stage {
        what.push("the verdict differs".to_string());
    } else if figures(a) != figures(b) {
        what.push("the figures differ".to_string());
    }
    (!what.is_empty()).then(|| what.join(", "))
}

/// Everything a run reports except its timings, exactly (floats by their bits).
fn figures(r: &CaseResult) -> String {
    let stages: Vec<String> = r
        .stages
        .iter()
        .map(|s| {
            format!(
                "{} {} {} {:x} {:x} {:?} {}",
                s.stage,
                s.checked,
                s.unbounded,
                s.max_observed.to_bits(),
                s.max_ratio.to_bits(),
                s.worst_pixel,
                s.non_finite
            )
        })
        .collect();
    format!(
        "{} {:x} {} {} {} {} {:?}",
        r.max_error,
        r.mean_error.to_bits(),
        r.failed_pixels,
        r.candidate_accepted,
        r.corner_pixels,
        r.non_finite,
        stages
    )
}

fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p != q)
        .count()
}

/// run-1.png and run-K.png of both programs, and the masks of the pixels that differ.
fn save_flake_images(dir: &Path, a: &Images, b: &Images, run: usize) -> Result<()> {
    let (w, h) = (a.width, a.height);
    for (program, x, y) in [
        ("plain", &a.plain, &b.plain),
        ("probe-variant", &a.probed, &b.probed),
    ] {
        report::write_png(&dir.join(format!("{program}-run-1.png")), w, h, x)?;
        report::write_png(&dir.join(format!("{program}-run-{run}.png")), w, h, y)?;
        let mask = report::difference_mask(x, y);
        report::write_png(&dir.join(format!("{program}-diff-mask.png")), w, h, &mask)?;
    }
    Ok(())
}
