//! Running one case on the device: the GPU's colours and probes against the CPU model, the
//! relaxed retry that QualityWarning stands for, the stability cases, the artefacts.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};

use super::fault::{self, Fault};
use super::verdict::{self, EXPECT_STAGE, LOOKUP_STAGE};
use super::{synthetic, Case, CaseKind, CaseResult, Status};
use crate::render::Frame;
use crate::vk::context::SetupError;
use crate::vk::Context;
use crate::{model_frame_with, render, report, Prepared};
use model::bounds::ProbeReport;
use model::compare::Comparison;
use model::Precision;

/// The images a scene case drew, for `--repeat` to compare bit for bit.
#[derive(Clone, PartialEq, Eq)]
pub struct Images {
    pub width: u32,
    pub height: u32,
    /// The plain program's colours, RGBA8.
    pub plain: Vec<u8>,
    /// The probe variant's colours, RGBA8.
    pub probed: Vec<u8>,
}

/// Runs one case on the device; failing cases write their artefacts under `out/<name>/`.
pub fn run_case(ctx: &Context, case: &Case, out: Option<&Path>, rerun: &str) -> CaseResult {
    run_once(ctx, case, out, rerun).0
}

/// One run of a case: its result and, for a scene case that drew, its images.
pub fn run_once(
    ctx: &Context,
    case: &Case,
    out: Option<&Path>,
    rerun: &str,
) -> (CaseResult, Option<Images>) {
    let start = Instant::now();
    let fault = fault::inject_fault(&case.name);
    let (mut result, images) = match run_case_inner(ctx, case, out, rerun, fault) {
        Ok(done) => done,
        Err(e) => (
            CaseResult::without_figures(&case.name, error_status(&e), format!("{e:#}")),
            None,
        ),
    };
    if fault == Fault::NonFinite {
        fault::make_non_finite(&mut result);
    }
    result.duration_s = start.elapsed().as_secs_f64();
    (result, images)
}

/// A device that lacks what the case needs is NotSupported, anything else that stops the set-up
/// a ResourceError: the typed `SetupError::NotSupported` anywhere in the error's chain decides.
fn error_status(e: &anyhow::Error) -> Status {
    let lacks = e.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<SetupError>(),
            Some(SetupError::NotSupported(_))
        )
    });
    if lacks {
        Status::NotSupported
    } else {
        Status::ResourceError
    }
}

fn run_case_inner(
    ctx: &Context,
    case: &Case,
    out: Option<&Path>,
    rerun: &str,
    fault: Fault,
) -> Result<(CaseResult, Option<Images>)> {
    let draws_its_own = match &case.kind {
        CaseKind::Sweep(_) | CaseKind::CubeTies => true,
        CaseKind::Hard(hard, form) => hard.scene(*form).is_none(),
        _ => false,
    };
    if draws_its_own && ctx.adversary.is_some() {
        // The sweeps, grids and ties draw with Vulkan renderers of their own; the adversary
        // stands in for a device where a case draws a scene.
        let detail = "the adversary device draws the scene cases; this case draws with Vulkan                       renderers of its own"
            .to_string();
        let r = CaseResult::without_figures(&case.name, Status::NotSupported, detail);
        return Ok((r, None));
    }
    let scene = match &case.kind {
        CaseKind::Scene(_) | CaseKind::SceneFile(_) => &case.scene().expect("a scene case"),
        CaseKind::Hard(hard, form) => match hard.scene(*form) {
            Some(s) => &s.clone(),
            None => {
                let r = synthetic::grid_case(ctx, case, *hard, *form, (out, rerun))?;
                return Ok((r, None));
            }
        },
        CaseKind::Sweep(sweep) => {
            return Ok((
                synthetic::sweep_case(ctx, case, *sweep, (out, rerun))?,
                None,
            ))
        }
        CaseKind::CubeTies => return Ok((synthetic::ties_case(ctx, case)?, None)),
        CaseKind::NearSingular => return Ok((synthetic::near_singular_case(case), None)),
    };
    let max = ctx.info.max_image_dimension_2d;
    if scene.width > max || scene.height > max {
        let detail = format!(
            "{}x{} exceeds maxImageDimension2D = {max}",
            scene.width, scene.height
        );
        let r = CaseResult::without_figures(&case.name, Status::NotSupported, detail);
        return Ok((r, None));
    }
    run_scene_case(ctx, case, scene, out, rerun, fault)
}

/// Inverts a 16x16 block of the frame (the `corrupt:`, `flaky:` and `probe-differs:` faults).
fn corrupt_frame(frame: &mut crate::render::Frame) {
    let w = frame.width as usize;
    for y in 0..(frame.height as usize).min(16) {
        for x in 0..w.min(16) {
            for c in 0..3 {
                frame.rgba[(y * w + x) * 4 + c] ^= 0xff;
            }
        }
    }
}

fn run_scene_case(
    ctx: &Context,
    case: &Case,
    scene: &crate::scene::Scene,
    out: Option<&Path>,
    rerun: &str,
    fault: Fault,
) -> Result<(CaseResult, Option<Images>)> {
    let mut prepared = Prepared::new(scene)?;
    let (frame, probed) = draw_plain_and_probed(ctx, &prepared, fault)?;
    let vertex_stage = probed
        .vertex_probe
        .as_ref()
        .and_then(|gpu| prepared.judge_vertices(gpu));
    let gpu_ms = frame.gpu_ms;
    let probes = probed
        .probes
        .as_ref()
        .context("the probe draw returned no probes")?;
    let device = Precision::for_device(
        ctx.info.sub_pixel_precision_bits,
        ctx.info.sub_texel_precision_bits,
    )
    .with_mipmap_bits(ctx.info.mipmap_precision_bits);
    // The probe variant must draw the same colours (unless a fault corrupted the plain frame).
    let drawn = model::verdict::Drawn {
        rgba: &frame.rgba,
        probes,
        probe_colours_differ: probed.rgba != frame.rgba && !fault.corrupts_frame(),
    };
    let judged = model::verdict::judge(
        |precision| model_frame_with(&prepared, precision),
        device,
        &drawn,
        vertex_stage,
        prepared.scene.mipmaps,
    );
    let (strict, report, model) = (judged.comparison, judged.report, judged.model);
    let (status, failing_stage, detail) = verdict::parts(judged.verdict);
    // Where the spec allows the frame's colour and the wanted one alike, the ported test's
    // oracle chose between outcomes the spec leaves open: no Fail of a right driver there.
    // A QualityWarning's frame is read at the relaxed tier it passed at.
    let relaxed = (status == Status::QualityWarning && !scene.expect.is_empty())
        .then(|| model_frame_with(&prepared, device.relaxed()));
    let open_at = relaxed.as_ref().unwrap_or(&model);
    let allowed = |x: u32, y: u32, colour: [u8; 4], tolerance: u8| {
        let at = ((y * open_at.width + x) * 4) as usize;
        let reference = &open_at.reference[at..at + 4];
        let near = (0..4).all(|c| colour[c].abs_diff(reference[c]) <= 1 + tolerance);
        near || open_at
            .candidates(x, y)
            .iter()
            .any(|e| e.accepts(colour, model::OUTPUT_ROUNDING_STEPS + tolerance))
    };
    let expectations: Vec<_> = scene
        .expect
        .iter()
        .map(|e| e.check_with(&frame.rgba, frame.width, allowed))
        .collect();
    let (status, failing_stage, detail) =
        with_expectations((status, failing_stage, detail), &expectations);
    let first_failure = failing_pixel(&failing_stage, &report, &strict, &expectations);
    if status != Status::Pass {
        if let Some(out) = out {
            let dir = out.join(&case.name);
            report::write_failure_artefacts(&dir, &frame, &model.reference, &strict)?;
            write_artefacts(&dir, &frame, &probed, scene, rerun)?;
            write_vertex_csv(&dir, &prepared, &probed)?;
            if let Some(at) = first_failure.or_else(|| strict.deepest_failure()) {
                super::pixel::write_pixel(&dir, &model, &frame.rgba, at)?;
            }
        }
    }
    // The images go to `--repeat`'s comparison; the artefacts above were their last other use.
    let images = Images {
        width: frame.width,
        height: frame.height,
        plain: frame.rgba,
        probed: probed.rgba,
    };
    let result = CaseResult {
        name: case.name.clone(),
        status,
        detail,
        max_error: strict.max_error,
        mean_error: strict.mean_error,
        failed_pixels: strict.failed,
        candidate_accepted: strict.candidate_accepted,
        corner_pixels: strict.any_accepted,
        gpu_ms,
        duration_s: 0.0,
        stages: report.stages,
        non_finite: report.non_finite,
        lod: report.lod,
        failing_stage,
        first_failure,
        expectations,
    };
    Ok((result, Some(images)))
}

/// A pixel where `stage` fails: the probed stage's worst pixel, else the first pixel whose
/// colour fails, or the worst pixel of the first failing expectation.
fn failing_pixel(
    stage: &str,
    report: &ProbeReport,
    strict: &Comparison,
    expectations: &[crate::scene::ExpectOutcome],
) -> Option<(u32, u32)> {
    if stage.is_empty() {
        return None;
    }
    if stage == EXPECT_STAGE {
        let e = expectations.iter().find(|e| !e.passed)?;
        return Some((e.worst_pixel[0], e.worst_pixel[1]));
    }
    // A stage charged by its probe: its worst pixel; charged by a LOD probe: the farthest λ;
    // charged by the colours (the LOD diagnosis, `colour`): a failing colour.
    let probed = report
        .stages
        .iter()
        .find(|s| s.stage == stage && (s.max_ratio > 1.0 || s.non_finite > 0))
        .and_then(|s| s.worst_pixel);
    let lod = || {
        report
            .lod
            .iter()
            .find(|l| stage == LOOKUP_STAGE && l.outside > 0)
            .and_then(|l| l.worst_pixel)
    };
    probed.or_else(lod).or_else(|| strict.deepest_failure())
}

/// The model's verdict with the scene's `[[expect]]` outcomes: each one reported in the
/// detail, and a failing one fails a case the model passed.
fn with_expectations(
    (status, stage, detail): (Status, String, String),
    outcomes: &[crate::scene::ExpectOutcome],
) -> (Status, String, String) {
    if outcomes.is_empty() {
        return (status, stage, detail);
    }
    let listed: Vec<String> = outcomes.iter().map(|o| o.to_string()).collect();
    let detail = [detail, listed.join("; ")]
        .into_iter()
        .filter(|d| !d.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    match outcomes.iter().all(|o| o.passed) || !status.is_success() {
        true => (status, stage, detail),
        false => (Status::Fail, EXPECT_STAGE.to_string(), detail),
    }
}

/// The plain frame and the probe variant's, with the fault's corruption applied.
fn draw_plain_and_probed(
    ctx: &Context,
    prepared: &Prepared,
    fault: Fault,
) -> Result<(Frame, Frame)> {
    let mut frame = render(ctx, prepared)?;
    if fault.corrupts_frame() {
        corrupt_frame(&mut frame);
    }
    let mut probed = crate::render_with_probes(ctx, prepared)?;
    if fault == Fault::ProbeDiffers {
        corrupt_frame(&mut probed);
    }
    Ok((frame, probed))
}

/// The rest of a failing scene case's artefacts in `dir`: the probes, the scene file and the
/// command that re-runs it; where the probe variant drew other colours, its image and the
/// mask of the pixels that differ.
fn write_artefacts(
    dir: &Path,
    frame: &crate::render::Frame,
    probed: &crate::render::Frame,
    scene: &crate::scene::Scene,
    rerun: &str,
) -> Result<()> {
    report::write_probes(dir, probed)?;
    if probed.rgba != frame.rgba {
        let (w, h) = (probed.width, probed.height);
        report::write_png(&dir.join("probe-variant.png"), w, h, &probed.rgba)?;
        let mask = report::difference_mask(&frame.rgba, &probed.rgba);
        report::write_png(&dir.join("probe-variant-diff-mask.png"), w, h, &mask)?;
    }
    std::fs::write(dir.join("scene.toml"), scene.to_toml()?)
        .with_context(|| format!("write {}", dir.join("scene.toml").display()))?;
    let scene = dir.join("scene.toml").display().to_string();
    let command = format!("{rerun} --scene {}\n", super::shell_word(&scene));
    std::fs::write(dir.join("command.txt"), command)
        .with_context(|| format!("write {}", dir.join("command.txt").display()))
}

/// The GPU set-up's per-vertex measures as `vertex.csv`, beside the probes.
pub fn write_vertex_csv(dir: &Path, prepared: &Prepared, probed: &Frame) -> Result<()> {
    let measures = probed
        .vertex_probe
        .as_ref()
        .and_then(|gpu| prepared.vertex_measures(gpu));
    let Some(measures) = measures else {
        return Ok(());
    };
    let path = dir.join("vertex.csv");
    std::fs::write(&path, model::vertex::vertex_csv(&measures))
        .with_context(|| format!("write {}", path.display()))
}
