//! Faults injected into named cases, to show the harness surviving what a broken driver does.

use super::{CaseResult, Status};

use std::sync::atomic::{AtomicUsize, Ordering};

/// The environment variable that injects a fault into a named case, to test the harness:
/// - `crash:<case>` aborts, `hang:<case>` never returns;
/// - `corrupt:<case>` damages the frame (a block of inverted pixels), so the case fails and
///   writes its artefacts; `flaky:<case>` does so on every second run only (`--repeat`);
/// - `probe-differs:<case>` damages only the probe variant's colours;
/// - `nonfinite:<case>` makes the case's figures infinite and NaN, as a driver that returns
///   Inf would;
/// - `garble:<case>` makes the worker write an unreadable result line for the case.
pub const FAULT_VAR: &str = "REFLECTBUMP_INJECT_FAULT";

/// What an injected fault does to a case that returns.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Fault {
    None,
    Corrupt,
    Flaky,
    ProbeDiffers,
    NonFinite,
}

impl Fault {
    /// Whether this run's plain frame is to be damaged; a flaky fault damages every second run
    /// of the process.
    pub(super) fn corrupts_frame(self) -> bool {
        static FLAKY_RUNS: AtomicUsize = AtomicUsize::new(0);
        match self {
            Fault::Corrupt => true,
            Fault::Flaky => FLAKY_RUNS.fetch_add(1, Ordering::SeqCst) % 2 == 1,
            _ => false,
        }
    }
}

/// Whether the worker is to garble the result line of case `name` (`garble:<case>`).
pub fn garbles(name: &str) -> bool {
    std::env::var(FAULT_VAR).is_ok_and(|spec| spec.strip_prefix("garble:") == Some(name))
}

/// Crashes or hangs here when asked to; otherwise says what to do to the case's outcome.
pub(super) fn inject_fault(name: &str) -> Fault {
    let Ok(spec) = std::env::var(FAULT_VAR) else {
        return Fault::None;
    };
    match spec.split_once(':') {
        Some(("crash", target)) if target == name => std::process::abort(),
        Some(("hang", target)) if target == name => loop {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        },
        Some(("corrupt", target)) if target == name => Fault::Corrupt,
        Some(("nonfinite", target)) if target == name => Fault::NonFinite,
        Some(("flaky", target)) if target == name => Fault::Flaky,
        Some(("probe-differs", target)) if target == name => Fault::ProbeDiffers,
        _ => Fault::None,
    }
}

/// The injected non-finite figures: the first stage's ratio infinite, the mean NaN.
pub(super) fn make_non_finite(r: &mut CaseResult) {
    if r.stages.is_empty() {
        r.stages.push(model::bounds::StageStat {
            stage: "lookup".into(),
            ..Default::default()
        });
    }
    r.stages[0].max_ratio = f64::INFINITY;
    r.stages[0].max_observed = f64::NAN;
    r.mean_error = f64::NAN;
    r.gpu_ms = f64::INFINITY;
    r.status = Status::Fail;
    r.failing_stage = r.stages[0].stage.clone();
    r.detail = format!(
        "stage {} out of bounds: observed/allowed inf (injected by {FAULT_VAR})",
        r.stages[0].stage
    );
}
