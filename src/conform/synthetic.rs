//! The synthetic cases, which draw no scene: the sweeps and grid hard cases (R at known texels,
//! rows and eye), the cube-face ties and the near-singular modelview. A failing grid case
//! writes its worst pixel under `OUT/<case>/`, as a scene case writes its frames.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};

use super::{Case, CaseResult, Status};
use crate::stability::{Conversion, GridStats, Hard, Sweep};
use crate::vk::Context;
use model::program::ReflectForm;

fn stability_result(case: &Case, stats: &GridStats, detail_extra: &str) -> CaseResult {
    let passed = stats.non_finite == 0 && stats.max_ratio <= 1.0;
    let mut r = CaseResult::without_figures(
        &case.name,
        if passed { Status::Pass } else { Status::Fail },
        format!(
            "{} px, max angle {:.3e} rad, observed/allowed {:.3} (fp32 bound {:.3}), unbounded {}, NaN/Inf {}{detail_extra}",
            stats.pixels, stats.max_angle, stats.max_ratio, stats.max_ratio_fp32, stats.unbounded, stats.non_finite
        ),
    );
    r.non_finite = stats.non_finite;
    if !passed {
        r.failing_stage = "lookup".into();
    }
    r.stages = vec![model::bounds::StageStat {
        stage: "lookup".into(),
        checked: stats.pixels,
        unbounded: stats.unbounded,
        max_observed: stats.max_angle,
        max_ratio: stats.max_ratio,
        worst_pixel: stats.worst.as_ref().map(|w| (w.pixel[0], w.pixel[1])),
        worst_vertex: None,
        non_finite: stats.non_finite,
    }];
    r
}

/// A failing grid case's worst pixel as `worst.json` (every input that decides R there, the
/// truth, the GPU's R, the two angles) and the command that re-runs the case.
fn write_worst(out: Option<&Path>, case: &Case, stats: &GridStats, rerun: &str) -> Result<()> {
    let (Some(out), Some(worst)) = (out, &stats.worst) else {
        return Ok(());
    };
    let dir = out.join(&case.name);
    std::fs::create_dir_all(&dir).with_context(|| format!("create {}", dir.display()))?;
    let json = serde_json::to_string_pretty(worst).context("worst pixel as JSON")?;
    std::fs::write(dir.join("worst.json"), json + "\n")
        .with_context(|| format!("write {}", dir.join("worst.json").display()))?;
    let command = format!("{rerun} --filter '^{}$'\n", regex::escape(&case.name));
    std::fs::write(dir.join("command.txt"), command)
        .with_context(|| format!("write {}", dir.join("command.txt").display()))
}

/// A grid case's verdict: Pass with the texels converted exactly, QualityWarning when only the
/// spec's conversion accuracy and the CTS's conversion precision hold (`Conversion::Relaxed`,
/// measured by `again`), else Fail; a case that does not pass leaves its worst pixel under `OUT/<case>/`.
fn grid_result(
    case: &Case,
    stats: &GridStats,
    detail_extra: &str,
    again: impl FnOnce(Conversion) -> Result<GridStats>,
    (out, rerun): (Option<&Path>, &str),
) -> Result<CaseResult> {
    let mut result = stability_result(case, stats, detail_extra);
    if result.status != Status::Fail {
        return Ok(result);
    }
    if stats.non_finite == 0 {
        let relaxed = again(Conversion::Relaxed)?;
        if relaxed.non_finite == 0 && relaxed.max_ratio <= 1.0 {
            result.status = Status::QualityWarning;
            result.failing_stage.clear();
            result.detail.push_str(&format!(
                "; within bounds only with the texels' conversion off by the spec's 1 part in \
                 2^16 and the CTS's one step: observed/allowed {:.3}",
                relaxed.max_ratio
            ));
        }
    }
    write_worst(out, case, stats, rerun)?;
    Ok(result)
}

fn not_supported(ctx: &Context, case: &Case, form: ReflectForm) -> Option<CaseResult> {
    (form == ReflectForm::Fp16 && !ctx.info.shader_float16).then(|| {
        CaseResult::without_figures(
            &case.name,
            Status::NotSupported,
            "the device lacks shaderFloat16".into(),
        )
    })
}

pub(super) fn grid_case(
    ctx: &Context,
    case: &Case,
    hard: Hard,
    form: ReflectForm,
    artefacts: (Option<&Path>, &str),
) -> Result<CaseResult> {
    if let Some(r) = not_supported(ctx, case, form) {
        return Ok(r);
    }
    let run = |conversion| -> Result<GridStats> {
        let mut total = GridStats::default();
        for (texels, format, inputs) in hard.grids() {
            let s = crate::stability::run_grid(ctx, texels, format, form, inputs, conversion)?;
            total.merge(s);
        }
        Ok(total)
    };
    grid_result(case, &run(Conversion::Strict)?, "", run, artefacts)
}

pub(super) fn sweep_case(
    ctx: &Context,
    case: &Case,
    sweep: Sweep,
    artefacts: (Option<&Path>, &str),
) -> Result<CaseResult> {
    let start = Instant::now();
    let stats = sweep.run(ctx, Conversion::Strict)?;
    let extra = format!(", {:.1} s", start.elapsed().as_secs_f64());
    grid_result(case, &stats, &extra, |c| sweep.run(ctx, c), artefacts)
}

pub(super) fn ties_case(ctx: &Context, case: &Case) -> Result<CaseResult> {
    let ties = crate::stability::cube_ties(ctx)?;
    let passed = ties.iter().all(|t| t.accepted);
    let detail = ties
        .iter()
        .map(|t| {
            if t.direction.iter().all(|c| *c == 0.0) {
                return format!(
                    "{:?} -> any colour (no face for the zero vector)",
                    t.direction
                );
            }
            let mut line = format!(
                "{:?} -> face {:?} of {:?}",
                t.direction, t.chosen, t.allowed
            );
            if !t.accepted {
                let is = if t.texels.is_empty() {
                    "no corner texel".to_string()
                } else {
                    t.texels.join(", ")
                };
                line.push_str(&format!(" (drew RGBA8 {:?}: {is})", t.pixel));
            }
            line
        })
        .collect::<Vec<_>>()
        .join("; ");
    Ok(pass_or_fail(case, passed, detail, "face"))
}

/// A case without image figures: Pass, or Fail charged to `stage`.
fn pass_or_fail(case: &Case, passed: bool, detail: String, stage: &str) -> CaseResult {
    let status = if passed { Status::Pass } else { Status::Fail };
    let mut r = CaseResult::without_figures(&case.name, status, detail);
    if !passed {
        r.failing_stage = stage.into();
    }
    r
}

pub(super) fn near_singular_case(case: &Case) -> CaseResult {
    let rows = crate::stability::near_singular_modelview();
    let passed = rows.iter().all(|&(_, angle, bound)| angle <= bound);
    let detail = rows
        .iter()
        .map(|(c, a, b)| format!("cond {c:.0e}: R moves {a:.2e} rad (bound {b:.2e})"))
        .collect::<Vec<_>>()
        .join("; ");
    // M^-T feeds the texel-matrix rows, so a wrong one shows first in the dot products.
    pass_or_fail(case, passed, detail, "dots")
}
