//! What a case reports: the CTS status vocabulary and the figures of one case.

use serde::{Deserialize, Serialize};

/// The VK-GL-CTS status vocabulary (framework/qphelper/qpTestLog.h).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Pass,
    /// Passes only the relaxed bound: the spec's minimum precision limits, not the device's.
    QualityWarning,
    /// The device lacks what the case needs (named in the detail).
    NotSupported,
    Fail,
    /// The case could not be set up (bad scene, texture file, allocation).
    ResourceError,
    Crash,
    Timeout,
    /// deqp-runner's word: repeated runs of the case (`--repeat`) gave different images or
    /// verdicts. Like deqp-runner, a flake does not fail the run, but it is listed in
    /// failures.csv and the summary, its differing images saved.
    Flake,
}

model::named!(Status, "status", "statuses", {
    Pass => "Pass",
    QualityWarning => "QualityWarning",
    NotSupported => "NotSupported",
    Fail => "Fail",
    ResourceError => "ResourceError",
    Crash => "Crash",
    Timeout => "Timeout",
    Flake => "Flake",
});

impl Status {
    /// deqp-runner's success set: a warning, a skip or a flake does not fail a run.
    pub fn is_success(self) -> bool {
        matches!(
            self,
            Status::Pass | Status::QualityWarning | Status::NotSupported | Status::Flake
        )
    }
}

/// One case's verdict and figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub status: Status,
    pub detail: String,
    pub max_error: u8,
    #[serde(with = "model::json_float")]
    pub mean_error: f64,
    pub failed_pixels: usize,
    pub candidate_accepted: usize,
    pub corner_pixels: usize,
    #[serde(with = "model::json_float")]
    pub gpu_ms: f64,
    #[serde(with = "model::json_float")]
    pub duration_s: f64,
    /// The probe check, stage by stage (observed / allowed per stage).
    #[serde(default)]
    pub stages: Vec<model::bounds::StageStat>,
    #[serde(default)]
    pub non_finite: usize,
    /// The LOD probes of the mip-mapped implicit-LOD lookups: the GPU's λ against the spec's
    /// interval and the ideal λ.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lod: Vec<model::lod_probe::LodStat>,
    /// The first stage, in program order, that a Fail is charged to: a probed stage
    /// (`operand`, `dots`, `eye`, `lookup`, `face`), or `colour` when every probed stage is in
    /// bounds and the final fetch or combination is not, or `expect` when the model passed and
    /// one of the scene's own `[[expect]]` colours did not; empty when nothing failed.
    #[serde(default)]
    pub failing_stage: String,
    /// A pixel where `failing_stage` fails (the stage's worst pixel, the first failing colour,
    /// or the failing expectation's worst pixel): where `--reduce` crops to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_failure: Option<(u32, u32)>,
    /// The scene's own expected colours, each with what the frame showed (`[[expect]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub expectations: Vec<crate::scene::ExpectOutcome>,
}

impl CaseResult {
    pub fn without_figures(name: &str, status: Status, detail: String) -> Self {
        Self {
            name: name.to_string(),
            status,
            detail,
            max_error: 0,
            mean_error: 0.0,
            failed_pixels: 0,
            candidate_accepted: 0,
            corner_pixels: 0,
            gpu_ms: 0.0,
            duration_s: 0.0,
            stages: Vec::new(),
            non_finite: 0,
            lod: Vec::new(),
            failing_stage: String::new(),
            first_failure: None,
            expectations: Vec::new(),
        }
    }

    /// The largest observed/allowed ratio over the probed stages.
    pub fn worst_stage_ratio(&self) -> f64 {
        self.stages.iter().map(|s| s.max_ratio).fold(0.0, f64::max)
    }

    /// ` lod <lookup> err <max>/<p99> outside <n>` per LOD-probed lookup.
    fn lod_figures(&self) -> String {
        self.lod
            .iter()
            .map(|l| {
                format!(
                    " lod {} err {:.3}/{:.3} outside {}",
                    l.lookup, l.max_error, l.p99_error, l.outside
                )
            })
            .collect()
    }

    pub fn line(&self) -> String {
        format!(
            "{:14} {:44} max_err {:3} mean_err {:.4} failed {:5} candidate_accepted {:5} (corner {:3}) stage_ratio {:.3} gpu_ms {:8.3}{}{}",
            self.status.name(),
            self.name,
            self.max_error,
            self.mean_error,
            self.failed_pixels,
            self.candidate_accepted,
            self.corner_pixels,
            self.worst_stage_ratio(),
            self.gpu_ms,
            self.lod_figures(),
            if self.detail.is_empty() { String::new() } else { format!("  ({})", self.detail) }
        )
    }
}
