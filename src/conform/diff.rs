//! What changed between two runs of the suite (`reflectbump report OLD NEW`): cases that
//! broke, were fixed, flaked, appeared or went missing, and figures that moved beyond what a
//! rerun on the same driver changes.

use super::run_info::CaseRecord;
use super::{CaseResult, RunnerStatus};

/// The kinds of change, each a word of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ChangeKind {
    /// A success before, a failure now.
    NewFailure,
    /// Failing both times, but otherwise: another status or another failing stage.
    FailureChanged,
    /// In the older run, not in the newer (deqp-runner's Missing).
    Missing,
    /// In the newer run only.
    NewCase,
    /// Reported Flake or KnownFlake now.
    Flake,
    /// A failure before, a success now.
    Fixed,
    /// A success both times with another status (Pass and QualityWarning, Skip).
    StatusChanged,
    /// The same status, with figures a rerun would not change moved.
    FiguresMoved,
}

model::named!(ChangeKind, "change", "changes", {
    NewFailure => "NewFailure",
    FailureChanged => "FailureChanged",
    Missing => "Missing",
    NewCase => "NewCase",
    Flake => "Flake",
    Fixed => "Fixed",
    StatusChanged => "StatusChanged",
    FiguresMoved => "FiguresMoved",
});

impl ChangeKind {
    /// Whether the change fails `report OLD NEW` (exit 1).
    pub fn is_regression(self) -> bool {
        matches!(
            self,
            ChangeKind::NewFailure | ChangeKind::FailureChanged | ChangeKind::Missing
        )
    }
}

/// One case's change, with what it is in words.
#[derive(Clone, Debug)]
pub struct Change {
    pub name: String,
    pub kind: ChangeKind,
    pub what: String,
}

/// The changes from `old` to `new`, regressions first, then by name. A new case is a
/// regression when it does not succeed.
pub fn compare_runs(old: &[CaseRecord], new: &[CaseRecord]) -> Vec<Change> {
    let old_by_name: std::collections::HashMap<&str, &CaseRecord> =
        old.iter().map(|r| (r.result.name.as_str(), r)).collect();
    let mut changes: Vec<Change> = new
        .iter()
        .filter_map(|n| match old_by_name.get(n.result.name.as_str()) {
            Some(o) => change(o, n),
            None => Some(Change {
                name: n.result.name.clone(),
                kind: match n.result.status.is_success() {
                    true => ChangeKind::NewCase,
                    false => ChangeKind::NewFailure,
                },
                what: format!("new case, {}", n.result.status.name()),
            }),
        })
        .collect();
    let new_names: std::collections::HashSet<&str> =
        new.iter().map(|r| r.result.name.as_str()).collect();
    changes.extend(
        old.iter()
            .filter(|o| !new_names.contains(o.result.name.as_str()))
            .map(|o| Change {
                name: o.result.name.clone(),
                kind: ChangeKind::Missing,
                what: format!("was {}, not in the newer run", o.result.status.name()),
            }),
    );
    changes.sort_by(|a, b| {
        (!a.kind.is_regression(), a.kind, &a.name).cmp(&(!b.kind.is_regression(), b.kind, &b.name))
    });
    changes
}

fn change(old: &CaseRecord, new: &CaseRecord) -> Option<Change> {
    let (o, n) = (&old.result, &new.result);
    let was = |r: &CaseResult| match r.failing_stage.is_empty() {
        true => r.status.name().to_string(),
        false => format!("{} at {}", r.status.name(), r.failing_stage),
    };
    let word = RunnerStatus::parse(&new.runner_status).ok();
    let flaked = matches!(word, Some(RunnerStatus::Flake | RunnerStatus::KnownFlake));
    let kind = if flaked && old.runner_status != new.runner_status {
        ChangeKind::Flake
    } else if o.status.is_success() && !n.status.is_success() {
        ChangeKind::NewFailure
    } else if !o.status.is_success() && n.status.is_success() {
        ChangeKind::Fixed
    } else if !n.status.is_success() && (o.status != n.status || o.failing_stage != n.failing_stage)
    {
        ChangeKind::FailureChanged
    } else if o.status != n.status {
        ChangeKind::StatusChanged
    } else if let Some(moved) = figures_moved(o, n) {
        return Some(Change {
            name: n.name.clone(),
            kind: ChangeKind::FiguresMoved,
            what: moved,
        });
    } else {
        return None;
    };
    Some(Change {
        name: n.name.clone(),
        kind,
        what: format!("{} -> {}", was(o), was(n)),
    })
}

/// The figures that moved, where any did beyond a rerun's noise. On one driver a rerun draws
/// the same pixels (`conform --repeat` holds them bit for bit), so the pixel figures have no
/// noise of their own; what is left is one step of the output rounding in max_err, and the
/// stage ratio's print precision. Times are noise on a shared machine and are not compared.
fn figures_moved(o: &CaseResult, n: &CaseResult) -> Option<String> {
    let mut moved = Vec::new();
    if o.max_error.abs_diff(n.max_error) > 1 {
        moved.push(format!("max_err {} -> {}", o.max_error, n.max_error));
    }
    if o.failed_pixels != n.failed_pixels {
        moved.push(format!("failed {} -> {}", o.failed_pixels, n.failed_pixels));
    }
    let (ro, rn) = (o.worst_stage_ratio(), n.worst_stage_ratio());
    if (ro - rn).abs() > 0.001 + 0.1 * ro.max(rn) {
        moved.push(format!("stage_ratio {ro:.3} -> {rn:.3}"));
    }
    (!moved.is_empty()).then(|| moved.join(", "))
}
