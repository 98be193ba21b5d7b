//! A drawn frame's verdict by the tier rule of `freedoms`: the probed stages first, then the
//! λ of the LOD probes, then the colours. A check that misses its Pass bound is tried again at
//! the CTS's relaxed tolerance; within it the frame is a QualityWarning whose detail names
//! the row (its operation, the sentence missed and the tolerance that held), beyond it a Fail
//! charged to the first stage out. Any image (a driver's, the adversary's) gets the same
//! verdict from the same model frames; nothing here knows Vulkan.

use crate::bounds::{ProbeReport, StageStat};
use crate::compare::{compare, Comparison, OUTPUT_ROUNDING};
use crate::frame::RELAXABLE;
use crate::freedoms::{freedom, FreedomId, Tier};
use crate::{ModelFrame, Precision};

/// The stage a failure is charged to when every probed stage is in bounds: the program's last
/// fetch (the cube or 2D environment texel) and what combines it into the output colour.
pub const COLOUR_STAGE: &str = "colour";
/// The dependent lookup, as the probes name it (`bounds::STAGES`).
pub const LOOKUP_STAGE: &str = "lookup";
/// How a Fail's detail names the LOD diagnosis: charged to `lookup`, its λ the fault.
pub const LOD_STAGE: &str = "lookup (LOD)";

/// A tier, the stage a Fail is charged to (empty otherwise) and what the check found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Verdict {
    /// Pass, QualityWarning or Fail.
    pub tier: Tier,
    /// The first failing stage of a Fail; empty for Pass and QualityWarning.
    pub stage: String,
    /// The figures behind a tier other than Pass.
    pub detail: String,
}

impl Verdict {
    /// A Pass.
    pub fn pass() -> Self {
        Self {
            tier: Tier::Pass,
            stage: String::new(),
            detail: String::new(),
        }
    }

    /// A QualityWarning.
    pub fn warning(detail: String) -> Self {
        Self {
            tier: Tier::QualityWarning,
            stage: String::new(),
            detail,
        }
    }

    /// A Fail charged to `stage`.
    pub fn fail(stage: &str, detail: String) -> Self {
        Self {
            tier: Tier::Fail,
            stage: stage.to_string(),
            detail,
        }
    }
}

/// What an implementation drew: the colour attachment (RGBA8) and the four probes (RGBA32F
/// per pixel: the operand with stage 0's λ in w, the dots, the eye, the lookup with the
/// dependent λ in w; glsl/include/stage_inputs.glsl).
#[derive(Clone, Copy, Debug)]
pub struct Drawn<'a> {
    /// The colours, RGBA8 row by row.
    pub rgba: &'a [u8],
    /// The probes.
    pub probes: &'a [Vec<[f32; 4]>; 4],
    /// The probe variant drew other colours than the plain program.
    pub probe_colours_differ: bool,
}

/// A frame's verdict, the figures it came from and the device-precision model frame (for the
/// artefacts of a case that does not pass).
pub struct Judgement<'a> {
    /// The verdict.
    pub verdict: Verdict,
    /// The colours against the device-precision model.
    pub comparison: Comparison,
    /// The probed stages against the device-precision model.
    pub report: ProbeReport,
    /// The model frame at the device's precision.
    pub model: ModelFrame<'a>,
}

/// What a QualityWarning of `row` says: the operation, the CTS tolerance that held, the Pass
/// bound missed and the spec section it comes from.
pub fn relaxed_detail(row: FreedomId) -> String {
    let f = freedom(row);
    let section = f.spec.split(':').next().unwrap_or(f.spec);
    format!(
        "{} within the CTS's relaxed tolerance, {}, not its Pass bound, {} ({section})",
        f.operation,
        f.relaxed.unwrap_or("-"),
        f.pass
    )
}

/// The first row whose relaxed tolerance alone makes `holds` true, else every relaxable row
/// at once; `None` where not even all of them do.
fn relaxed_row(device: Precision, holds: impl Fn(Precision) -> bool) -> Option<String> {
    holds(device.relaxed()).then(|| single_relaxed_row(device, holds))
}

/// `relaxed_row` where every row at once is known to hold.
fn single_relaxed_row(device: Precision, holds: impl Fn(Precision) -> bool) -> String {
    let one = RELAXABLE
        .iter()
        .find(|&&row| holds(device.relaxed_row(row)));
    match one {
        Some(&row) => relaxed_detail(row),
        None => format!(
            "only with every row at the CTS's relaxed tolerance ({})",
            RELAXABLE.map(|r| format!("{r:?}")).join(", ")
        ),
    }
}

/// The probed stages' verdict: NaN or Inf is a Fail at the first stage that has one; a stage
/// out of its bounds a QualityWarning where the relaxed bounds hold it, else a Fail there.
/// `None` when every stage is in bounds.
fn stage_verdict<'a>(
    report: &ProbeReport,
    frame_at: &impl Fn(Precision) -> ModelFrame<'a>,
    device: Precision,
    drawn: &Drawn,
) -> Option<Verdict> {
    if report.non_finite > 0 {
        let stage = report.first_non_finite_stage().unwrap_or(COLOUR_STAGE);
        let detail = format!(
            "{} pixels with NaN or Inf in a probe, first in stage {stage}",
            report.non_finite
        );
        return Some(Verdict::fail(stage, detail));
    }
    let stage = report.first_failing_stage()?;
    let what = format!(
        "stage {} out of bounds: observed/allowed {:.3} at {:?}",
        stage.stage,
        stage.max_ratio,
        stage.worst_pixel.unwrap_or_default()
    );
    // The vertex stage has no relaxed tolerance (its rows are the SPIR-V arithmetic's).
    if stage.stage == crate::vertex::VERTEX_STAGE {
        return Some(Verdict::fail(&stage.stage, what));
    }
    // One relaxed frame decides the tier and, for a Fail, the stage it names.
    let relaxed = frame_at(device.relaxed()).check_probes(drawn.probes);
    Some(if relaxed.passed() {
        let row = single_relaxed_row(device, |p| frame_at(p).check_probes(drawn.probes).passed());
        Verdict::warning(format!("{what}; {row}"))
    } else {
        beyond_relaxed(stage, what, &relaxed)
    })
}

/// A Fail names the first stage beyond even the CTS's relaxed tolerances (`relaxed`): an
/// earlier stage beyond only its Pass bound (a QualityWarning alone) is not the stage the bug
/// is in.
fn beyond_relaxed(first: &StageStat, what: String, relaxed: &ProbeReport) -> Verdict {
    match relaxed.first_failing_stage() {
        Some(s) if s.stage != first.stage => Verdict::fail(
            &s.stage,
            format!(
                "stage {} out of bounds at the CTS's relaxed tolerances: observed/allowed {:.3} \
                 at {:?}; before it, {what}, within them",
                s.stage,
                s.max_ratio,
                s.worst_pixel.unwrap_or_default()
            ),
        ),
        _ => Verdict::fail(&first.stage, what),
    }
}

/// The LOD probes' verdict: a λ outside the interval the device's mipmapPrecisionBits allow
/// is a QualityWarning where the relaxed rows (λ at 4 bits, the cube's neighbours) hold it,
/// else a Fail at `lookup`. `None` when every λ is in bounds.
fn lod_verdict<'a>(
    report: &ProbeReport,
    frame_at: &impl Fn(Precision) -> ModelFrame<'a>,
    device: Precision,
    drawn: &Drawn,
) -> Option<Verdict> {
    let l = report.lod.iter().find(|l| l.outside > 0)?;
    let what = format!(
        "the {} lookup's λ lies outside the spec's interval on {} pixels, by up to {:.3} at {:?}",
        l.lookup,
        l.outside,
        l.max_excess,
        l.worst_pixel.unwrap_or_default()
    );
    let holds = |p: Precision| {
        let [operand, _, _, lookup] = drawn.probes;
        frame_at(p)
            .check_lod_probes(operand, lookup)
            .iter()
            .all(|r| r.outside == 0)
    };
    Some(match relaxed_row(device, holds) {
        Some(row) => Verdict::warning(format!("{what}; {row}")),
        None => Verdict::fail(LOOKUP_STAGE, format!("stage {LOD_STAGE}: {what}")),
    })
}

/// The colours' verdict once every stage is in bounds: Pass at the device's precision, a
/// QualityWarning at the relaxed tier, else a Fail at `lookup` where any level would do (the
/// LOD diagnosis, mip-mapped scenes) or at `colour`.
fn colour_verdict<'a>(
    strict: &Comparison,
    frame_at: &impl Fn(Precision) -> ModelFrame<'a>,
    device: Precision,
    drawn: &Drawn,
    mipmapped: bool,
) -> Verdict {
    if strict.passed() {
        return Verdict::pass();
    }
    let passes = |p: Precision| check(&frame_at(p), drawn.rgba).passed();
    if let Some(row) = relaxed_row(device, passes) {
        return Verdict::warning(format!(
            "{} pixels off the device-precision model; {row}",
            strict.failed
        ));
    }
    let at = strict.first_failure.unwrap_or_default();
    if mipmapped && passes(device.with_any_lod()) {
        return Verdict::fail(
            LOOKUP_STAGE,
            format!(
                "stage {LOD_STAGE}: {} pixels fail, first at {at:?}, and pass at some other \
                 level: the level of detail is outside what the spec allows; every probed \
                 stage in bounds",
                strict.failed
            ),
        );
    }
    Verdict::fail(
        COLOUR_STAGE,
        format!(
            "stage {COLOUR_STAGE}: {} pixels fail, first at {at:?}; every probed stage in bounds",
            strict.failed
        ),
    )
}

/// A frame's colours against a model frame.
pub fn check(model: &ModelFrame, rgba: &[u8]) -> Comparison {
    compare(
        rgba,
        &model.reference,
        model.width,
        model.height,
        OUTPUT_ROUNDING,
        |x, y| model.candidates(x, y),
    )
}

/// The verdict on a drawn frame. `frame_at` makes the model's frame of the same draw at a
/// precision (the device's, and the relaxed ones a QualityWarning needs); `vertex` is the GPU
/// set-up's vertex stage where it ran; `mipmapped` allows the LOD diagnosis.
pub fn judge<'a>(
    frame_at: impl Fn(Precision) -> ModelFrame<'a>,
    device: Precision,
    drawn: &Drawn,
    vertex: Option<StageStat>,
    mipmapped: bool,
) -> Judgement<'a> {
    let model = frame_at(device);
    let comparison = check(&model, drawn.rgba);
    let mut report = model.check_probes(drawn.probes);
    if let Some(stage) = vertex {
        // The vertex stage comes first in program order.
        report.non_finite += stage.non_finite;
        report.stages.insert(0, stage);
    }
    let verdict = if drawn.probe_colours_differ {
        Verdict::fail(
            COLOUR_STAGE,
            "the probe variant draws other colours than the plain program".to_string(),
        )
    } else {
        match stage_verdict(&report, &frame_at, device, drawn) {
            Some(v) if v.tier == Tier::Fail => v,
            // The stages need a relaxed row: the later checks may take every relaxation, and
            // the worse verdict stands.
            Some(stages) => {
                let later = combined(&report, &comparison, &frame_at, device, drawn, mipmapped);
                match later.tier {
                    Tier::Fail => later,
                    Tier::QualityWarning => {
                        Verdict::warning(format!("{}; {}", stages.detail, later.detail))
                    }
                    Tier::Pass => stages,
                }
            }
            // Every stage in bounds at the device's precision, stage 0's fetch included: the
            // later checks' retries keep stage 0 at its Pass bound.
            None => combined(
                &report,
                &comparison,
                &|p: Precision| frame_at(p.with_stage0_strict()),
                device,
                drawn,
                mipmapped,
            ),
        }
    };
    Judgement {
        verdict,
        comparison,
        report,
        model,
    }
}

/// With every stage in bounds: a Fail of the λ stands, a QualityWarning of the λ stands only
/// where the colours pass (joined to theirs), else the colours' verdict.
fn combined<'a>(
    report: &ProbeReport,
    comparison: &Comparison,
    frame_at: &impl Fn(Precision) -> ModelFrame<'a>,
    device: Precision,
    drawn: &Drawn,
    mipmapped: bool,
) -> Verdict {
    let lod = lod_verdict(report, frame_at, device, drawn);
    if let Some(fail) = lod.clone().filter(|l| l.tier == Tier::Fail) {
        return fail;
    }
    let colours = colour_verdict(comparison, frame_at, device, drawn, mipmapped);
    match lod {
        Some(lod) if colours.tier == Tier::Pass => lod,
        Some(lod) if colours.tier == Tier::QualityWarning => {
            Verdict::warning(format!("{}; {}", colours.detail, lod.detail))
        }
        _ => colours,
    }
}
