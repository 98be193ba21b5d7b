//! The files CI systems read: results.csv and failures.csv (deqp-runner's), JSON, JUnit.

use std::path::Path;

use anyhow::{Context as _, Result};

use super::{CaseResult, Expectations, RunnerStatus, Status};

/// results.csv (every case: `test,status,duration_s`) and failures.csv (`test,status`, the
/// cases that fail the run or are improvements, and flakes, usable as a baseline), sorted by
/// name, in deqp-runner's words against `expected` and without a header, as deqp-runner
/// writes them (its `from_csv` would read a header as a case).
pub fn write_csvs(dir: &Path, results: &[CaseResult], expected: &Expectations) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let mut sorted: Vec<(&CaseResult, RunnerStatus)> =
        results.iter().map(|r| (r, expected.status_of(r))).collect();
    sorted.sort_by(|a, b| a.0.name.cmp(&b.0.name));
    let all: String = sorted
        .iter()
        .map(|(r, s)| format!("{},{},{:.3}\n", r.name, s.name(), r.duration_s))
        .collect();
    // A flake is listed although it does not fail the run, so that it is never hidden.
    let failures: String = sorted
        .iter()
        .filter(|(_, s)| !s.is_success() || *s == RunnerStatus::Flake)
        .map(|(r, s)| format!("{},{}\n", r.name, s.name()))
        .collect();
    std::fs::write(dir.join("results.csv"), all).context("write results.csv")?;
    std::fs::write(dir.join("failures.csv"), failures).context("write failures.csv")
}

/// The JSON report: the device, every case's figures, and the shader modules the run replaced.
pub fn write_json(
    path: &Path,
    device: &crate::vk::DeviceInfo,
    results: &[CaseResult],
    shaders: Option<&crate::vk::shaders::Overrides>,
) -> Result<()> {
    let mut doc = serde_json::json!({
        "device": {
            "name": device.name,
            "driver_info": device.driver_info,
            "api_version": crate::vk::device::version_string(device.api_version),
            "sub_pixel_precision_bits": device.sub_pixel_precision_bits,
            "sub_texel_precision_bits": device.sub_texel_precision_bits,
        },
        "cases": results,
    });
    // A run with replaced shader modules says which, so its verdicts name the programs judged.
    if let Some(o) = shaders {
        doc["shaders"] = serde_json::to_value(o)?;
    }
    write_file(path, serde_json::to_string_pretty(&doc)?.as_bytes())
}

/// JUnit XML, one test case per case, failures carrying the detail.
pub fn write_junit(path: &Path, results: &[CaseResult]) -> Result<()> {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    let mut suite = TestSuite::new("reflectbump");
    for r in results {
        let mut status = match r.status {
            Status::Pass | Status::QualityWarning | Status::Flake => TestCaseStatus::success(),
            Status::NotSupported => TestCaseStatus::skipped(),
            Status::Fail => TestCaseStatus::non_success(NonSuccessKind::Failure),
            Status::ResourceError | Status::Crash | Status::Timeout => {
                TestCaseStatus::non_success(NonSuccessKind::Error)
            }
        };
        if !r.detail.is_empty() || r.status != Status::Pass {
            status.set_message(format!("{}: {}", r.status.name(), r.detail));
        }
        let mut case = TestCase::new(r.name.clone(), status);
        case.set_time(std::time::Duration::from_secs_f64(r.duration_s));
        suite.add_test_case(case);
    }
    let mut report = Report::new("reflectbump conform");
    report.add_test_suite(suite);
    write_file(
        path,
        report.to_string().context("serialise JUnit")?.as_bytes(),
    )
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    }
    std::fs::write(path, bytes).with_context(|| format!("write {}", path.display()))
}
