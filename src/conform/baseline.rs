//! deqp-runner's status words, baselines in its `name,Status` form, and a run's verdict
//! against one. The rules are deqp-runner 0.24's (src/runner_results.rs `with_baseline`,
//! src/lib.rs `translate_result`), so one baseline file serves this runner and gtest-runner.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context as _, Result};

use super::{CaseResult, Status};

/// deqp-runner's `TestStatus`: what one run of a case came to, before any baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    Pass,
    Fail,
    Crash,
    Skip,
    Warn,
    Timeout,
}

/// deqp-runner's `RunnerStatus`: the word results.csv and failures.csv carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum RunnerStatus {
    Pass,
    Fail,
    Skip,
    Crash,
    Flake,
    KnownFlake,
    Warn,
    Missing,
    ExpectedFail,
    UnexpectedImprovement(Outcome),
    Timeout,
}

impl Outcome {
    /// The CTS word's dEQP outcome, as deqp-runner's `parse_deqp` reads it: QualityWarning is
    /// Warn, NotSupported Skip, ResourceError Fail.
    pub fn of(status: Status) -> Outcome {
        match status {
            Status::Pass => Outcome::Pass,
            Status::QualityWarning => Outcome::Warn,
            Status::NotSupported => Outcome::Skip,
            // A flake's last run failed or passed; the runner word is Flake either way.
            Status::Fail | Status::ResourceError | Status::Flake => Outcome::Fail,
            Status::Crash => Outcome::Crash,
            Status::Timeout => Outcome::Timeout,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Outcome::Pass => "Pass",
            Outcome::Fail => "Fail",
            Outcome::Crash => "Crash",
            Outcome::Skip => "Skip",
            Outcome::Warn => "Warn",
            Outcome::Timeout => "Timeout",
        }
    }
}

impl RunnerStatus {
    /// deqp-runner's success set: these do not fail a run.
    pub fn is_success(self) -> bool {
        use RunnerStatus::*;
        matches!(self, Pass | Skip | Warn | Flake | KnownFlake | ExpectedFail)
    }

    /// Whether the status is the run's failure, not an improvement it reports.
    pub fn is_regression(self) -> bool {
        !self.is_success() && !matches!(self, RunnerStatus::UnexpectedImprovement(_))
    }

    /// The word in results.csv, e.g. `UnexpectedImprovement(Pass)`.
    pub fn name(self) -> String {
        use RunnerStatus::*;
        match self {
            Pass => "Pass".into(),
            Fail => "Fail".into(),
            Skip => "Skip".into(),
            Crash => "Crash".into(),
            Flake => "Flake".into(),
            KnownFlake => "KnownFlake".into(),
            Warn => "Warn".into(),
            Missing => "Missing".into(),
            ExpectedFail => "ExpectedFail".into(),
            UnexpectedImprovement(o) => format!("UnexpectedImprovement({})", o.name()),
            Timeout => "Timeout".into(),
        }
    }

    /// Reads deqp-runner's words, and this runner's CTS words as deqp-runner's dEQP parser
    /// reads them (QualityWarning as Warn, NotSupported as Skip, ResourceError as Fail), so a
    /// baseline written before either convention still reads.
    pub fn parse(word: &str) -> Result<RunnerStatus, String> {
        use RunnerStatus::*;
        if let Some(inner) = word
            .strip_prefix("UnexpectedImprovement(")
            .and_then(|w| w.strip_suffix(')'))
        {
            return match RunnerStatus::parse(inner)? {
                Pass => Ok(UnexpectedImprovement(Outcome::Pass)),
                Fail => Ok(UnexpectedImprovement(Outcome::Fail)),
                Crash => Ok(UnexpectedImprovement(Outcome::Crash)),
                Skip => Ok(UnexpectedImprovement(Outcome::Skip)),
                Warn => Ok(UnexpectedImprovement(Outcome::Warn)),
                Timeout => Ok(UnexpectedImprovement(Outcome::Timeout)),
                _ => Err(format!("{word:?} is not a status")),
            };
        }
        Ok(match word {
            "Pass" => Pass,
            "Fail" | "ResourceError" => Fail,
            "Skip" | "NotSupported" => Skip,
            "Crash" => Crash,
            "Flake" => Flake,
            "KnownFlake" => KnownFlake,
            "Warn" | "QualityWarning" => Warn,
            "Missing" => Missing,
            "ExpectedFail" => ExpectedFail,
            "Timeout" => Timeout,
            _ => {
                return Err(format!(
                    "{word:?} is not a status: one of deqp-runner's Pass, Fail, Skip, Crash, \
                     Flake, KnownFlake, Warn, Missing, ExpectedFail, UnexpectedImprovement(..), \
                     Timeout (or the CTS's QualityWarning, NotSupported, ResourceError)"
                ))
            }
        })
    }

    /// deqp-runner's `with_baseline`: the outcome read against the baseline's word.
    fn against(outcome: Outcome, baseline: Option<RunnerStatus>) -> RunnerStatus {
        use RunnerStatus as R;
        let Some(b) = baseline else {
            return R::plain(outcome);
        };
        let improved = R::UnexpectedImprovement(outcome);
        match outcome {
            Outcome::Fail => match b {
                R::Fail | R::ExpectedFail => R::ExpectedFail,
                R::Crash | R::Timeout => improved,
                _ => R::Fail,
            },
            Outcome::Pass => match b {
                R::Fail | R::Crash | R::Missing | R::Timeout => improved,
                _ => R::Pass,
            },
            Outcome::Crash => match b {
                R::Crash | R::ExpectedFail => R::ExpectedFail,
                _ => R::Crash,
            },
            Outcome::Warn => match b {
                R::Fail | R::Crash => improved,
                R::Warn => R::ExpectedFail,
                _ => R::Warn,
            },
            Outcome::Skip => match b {
                R::Fail | R::Crash | R::Missing | R::Timeout => improved,
                _ => R::Skip,
            },
            Outcome::Timeout => match b {
                R::Timeout => R::ExpectedFail,
                _ => R::Timeout,
            },
        }
    }

    fn plain(outcome: Outcome) -> RunnerStatus {
        match outcome {
            Outcome::Pass => RunnerStatus::Pass,
            Outcome::Fail => RunnerStatus::Fail,
            Outcome::Crash => RunnerStatus::Crash,
            Outcome::Skip => RunnerStatus::Skip,
            Outcome::Warn => RunnerStatus::Warn,
            Outcome::Timeout => RunnerStatus::Timeout,
        }
    }
}

/// A baseline (failures.csv of another run, or a results.csv): case name -> status word.
pub type Baseline = BTreeMap<String, RunnerStatus>;

/// What a run's results are judged against: the baseline, and the `--flakes` patterns whose
/// failures count as known flakes.
#[derive(Default)]
pub struct Expectations {
    pub baseline: Baseline,
    pub flakes: Option<regex::RegexSet>,
}

impl Expectations {
    /// A result's word in results.csv: a `--repeat` flake is Flake; otherwise deqp-runner's
    /// rule, the outcome against the baseline, then a non-success of a `--flakes` case
    /// KnownFlake.
    pub fn status_of(&self, r: &CaseResult) -> RunnerStatus {
        if r.status == Status::Flake {
            return RunnerStatus::Flake;
        }
        let s = RunnerStatus::against(Outcome::of(r.status), self.baseline.get(&r.name).copied());
        let known_flake = self.flakes.as_ref().is_some_and(|f| f.is_match(&r.name));
        if !s.is_success() && known_flake {
            RunnerStatus::KnownFlake
        } else {
            s
        }
    }
}

/// A baseline in deqp-runner's form: `name,Status` a line (further fields, such as
/// results.csv's duration, ignored), `#` comments and blank lines skipped, a name twice an
/// error, as deqp-runner's `RunnerResults::from_csv` reads it.
pub fn read_baseline(path: &Path) -> Result<Baseline> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read baseline {}", path.display()))?;
    let mut out = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let mut fields = line.split(',');
        let (Some(name), Some(status)) = (fields.next(), fields.next()) else {
            bail!(
                "{}:{}: expected `test,status`, got {line:?}",
                path.display(),
                i + 1
            );
        };
        let status = RunnerStatus::parse(status.trim())
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", path.display(), i + 1))?;
        if out.insert(name.trim().to_string(), status).is_some() {
            bail!(
                "{}:{}: {} is listed twice (deqp-runner refuses such a baseline too)",
                path.display(),
                i + 1,
                name.trim()
            );
        }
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

pub fn verdict(results: &[CaseResult], expected: &Expectations) -> RunVerdict {
    let statuses: Vec<RunnerStatus> = results.iter().map(|r| expected.status_of(r)).collect();
    if statuses.iter().any(|s| s.is_regression()) {
        RunVerdict::Regression
    } else if statuses.iter().any(|s| !s.is_success()) {
        RunVerdict::UnexpectedImprovement
    } else {
        RunVerdict::Good
    }
}
