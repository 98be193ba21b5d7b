//! Baselines of expected failures and the verdict of a run against one.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context as _, Result};

use super::{CaseResult, Status};

/// A baseline in deqp-runner's failures.csv format: `test,status` per line.
pub fn read_baseline(path: &Path) -> Result<BTreeMap<String, Status>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read baseline {}", path.display()))?;
    let mut out = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((name, status)) = line.split_once(',') else {
            bail!(
                "{}:{}: expected `test,status`, got {line:?}",
                path.display(),
                i + 1
            );
        };
        let status = Status::parse(status.trim())
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", path.display(), i + 1))?;
        out.insert(name.trim().to_string(), status);
    }
    Ok(out)
}

/// How a run compares with its baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunVerdict {
    /// Every case is a success or an expected failure.
    Good,
    /// Some case fails that the baseline does not expect (exit 1).
    Regression,
    /// Nothing regressed, but some expected failure now passes (exit 2).
    UnexpectedImprovement,
}

pub fn verdict(results: &[CaseResult], baseline: &BTreeMap<String, Status>) -> RunVerdict {
    let mut improved = false;
    for r in results {
        match (baseline.get(&r.name), r.status.is_success()) {
            (Some(&expected), _) if expected == r.status => {}
            // A case known to flake passes on some runs: that is no improvement.
            (Some(Status::Flake), true) => {}
            (None, true) => {}
            (None, false) => return RunVerdict::Regression,
            (Some(_), false) => return RunVerdict::Regression,
            (Some(_), true) => improved = true,
        }
    }
    if improved {
        RunVerdict::UnexpectedImprovement
    } else {
        RunVerdict::Good
    }
}
