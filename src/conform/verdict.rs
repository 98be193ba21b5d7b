//! A scene case's verdict from its probed stages and its colours: the stage a failure is
//! charged to, the relaxed retry that QualityWarning stands for, and the LOD diagnosis.

use crate::compare::Comparison;
use crate::render::Frame;
use crate::{model_frame_with, Prepared};
use model::bounds::ProbeReport;
use model::{ModelFrame, Precision};

use super::Status;

/// The stage a failure is charged to when every probed stage is in bounds: the program's last
/// fetch (the cube or 2D environment texel) and what combines it into the output colour.
pub const COLOUR_STAGE: &str = "colour";
/// The dependent lookup, as the probes name it (`model::bounds::STAGES`).
pub const LOOKUP_STAGE: &str = "lookup";
/// How a Fail's detail names the LOD diagnosis: charged to `lookup`, its λ the fault.
const LOD_STAGE: &str = "lookup (LOD)";

/// Every stage a `Fail` can name, in program order: the GPU set-up's vertex program, the
/// probed fragment stages, the LOD diagnosis (reported as `lookup`, "(LOD)" in the detail),
/// the colour, and a scene file's own expected colours (docs/conformance.md's stage table).
pub const FAILING_STAGES: [&str; 9] = [
    model::vertex::VERTEX_STAGE,
    model::bounds::STAGES[0],
    model::bounds::STAGES[1],
    model::bounds::STAGES[2],
    LOOKUP_STAGE,
    LOD_STAGE,
    model::bounds::STAGES[4],
    COLOUR_STAGE,
    super::run::EXPECT_STAGE,
];

/// The spec's minimum precision limits (subPixelPrecisionBits and subTexelPrecisionBits are at
/// least 4, Vulkan "Limit Requirements"): the relaxed bound that QualityWarning stands for.
pub const SPEC_MINIMUM_PRECISION_BITS: u32 = 4;

/// A failing verdict from the probed stages, first non-finite values, then the first stage
/// out of its bounds; `None` when every stage is in bounds.
pub(super) fn stage_verdict(report: &ProbeReport) -> Option<(Status, String, String)> {
    if report.non_finite > 0 {
        let stage = report
            .first_non_finite_stage()
            .unwrap_or(COLOUR_STAGE)
            .to_string();
        let detail = format!(
            "{} pixels with NaN or Inf in a probe, first in stage {stage}",
            report.non_finite
        );
        return Some((Status::Fail, stage, detail));
    }
    let stage = report.first_failing_stage()?;
    Some((
        Status::Fail,
        stage.stage.clone(),
        format!(
            "stage {} out of bounds: observed/allowed {:.3} at {:?}",
            stage.stage,
            stage.max_ratio,
            stage.worst_pixel.unwrap_or_default()
        ),
    ))
}

/// A LOD probe's λ (textureQueryLod) outside the interval the spec allows with the device's
/// mipmapPrecisionBits: OpImageQueryLod returns the λ a lookup there would compute, so it obeys
/// the same "LOD Operation" the lookup does. Within the interval of the spec's minimum
/// mipmapPrecisionBits (4, "Limit Requirements") and the CTS's neighbour tolerance for cube
/// lookups (`Precision::neighbour_cube_lod`) it is a QualityWarning, as the relaxed retry of
/// the colours is; beyond that a Fail at `lookup`. `None` when every λ is in bounds.
pub(super) fn lod_probe_verdict(
    report: &ProbeReport,
    (prepared, model): (&Prepared, &ModelFrame),
    probes: &[Vec<[f32; 4]>; 4],
) -> Option<(Status, String, String)> {
    let l = report.lod.iter().find(|l| l.outside > 0)?;
    let min = SPEC_MINIMUM_PRECISION_BITS;
    let relaxed = model
        .precision()
        .with_mipmap_bits(min)
        .with_neighbour_cube_lod();
    let relaxed = model_frame_with(prepared, relaxed);
    let relaxed = relaxed.check_lod_probes(&probes[0], &probes[3]);
    let within_minimum = relaxed.iter().all(|r| r.outside == 0);
    let what = format!(
        "the {} lookup's λ lies outside the spec's interval on {} pixels, by up to {:.3} at {:?}",
        l.lookup,
        l.outside,
        l.max_excess,
        l.worst_pixel.unwrap_or_default()
    );
    Some(if within_minimum {
        (
            Status::QualityWarning,
            String::new(),
            format!("{what} with the device's mipmapPrecisionBits; within it with {min}"),
        )
    } else {
        (
            Status::Fail,
            LOOKUP_STAGE.to_string(),
            format!("stage {LOD_STAGE}: {what}"),
        )
    })
}

/// The verdict on the colours once every stage is in bounds: Pass with the device's precision,
/// QualityWarning with only the spec's minimum precision, else Fail at `colour`.
pub(super) fn colour_verdict(
    prepared: &Prepared,
    model: &ModelFrame,
    frame: &Frame,
    strict: &Comparison,
) -> (Status, String, String) {
    if strict.passed() {
        return (Status::Pass, String::new(), String::new());
    }
    let min = SPEC_MINIMUM_PRECISION_BITS;
    if passes_with(prepared, frame, Precision::for_device(min, min)) {
        return (
            Status::QualityWarning,
            String::new(),
            format!("passes only with {min} sub-pixel, sub-texel and mipmap precision bits"),
        );
    }
    let at = strict.first_failure.unwrap_or_default();
    if let Some(diagnosis) = lod_diagnosis(prepared, model, frame, strict) {
        return (Status::Fail, LOOKUP_STAGE.to_string(), diagnosis);
    }
    (
        Status::Fail,
        COLOUR_STAGE.to_string(),
        format!(
            "stage {COLOUR_STAGE}: {} pixels fail, first at {at:?}; every probed stage in bounds",
            strict.failed
        ),
    )
}

/// A mip-mapped case whose failing pixels all pass once any level is accepted: the colours
/// are right but read from the wrong levels, so the fault is in a lookup's level of detail.
fn lod_diagnosis(
    prepared: &Prepared,
    model: &ModelFrame,
    frame: &Frame,
    strict: &Comparison,
) -> Option<String> {
    if !prepared.scene.mipmaps {
        return None;
    }
    let at = strict.first_failure.unwrap_or_default();
    passes_with(prepared, frame, model.precision().with_any_lod()).then(|| {
        format!(
            "stage {LOD_STAGE}: {} pixels fail, first at {at:?}, and pass at some \
             other level: the level of detail is outside what the spec allows; every probed \
             stage in bounds",
            strict.failed
        )
    })
}

/// Whether `frame` passes the model of `prepared` verified with `precision`.
fn passes_with(prepared: &Prepared, frame: &Frame, precision: Precision) -> bool {
    crate::check(&model_frame_with(prepared, precision), frame).passed()
}
