//! The files CI systems read: results.csv and failures.csv (deqp-runner's), JSON, JUnit.

use std::path::Path;

use anyhow::{Context as _, Result};

use super::{CaseResult, Status};

/// results.csv (every case: `test,status,duration_s`) and failures.csv (non-successes:
/// `test,status`, usable as a baseline), sorted by name, as deqp-runner writes them.
pub fn write_csvs(dir: &Path, results: &[CaseResult]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let mut sorted: Vec<&CaseResult> = results.iter().collect();
    sorted.sort_by(|a, b| a.name.cmp(&b.name));
    let all: String = sorted
        .iter()
        .map(|r| format!("{},{},{:.3}\n", r.name, r.status.name(), r.duration_s))
        .collect();
    let failures: String = sorted
        .iter()
        .filter(|r| r.status.is_listed_failure())
        .map(|r| format!("{},{}\n", r.name, r.status.name()))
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
            "api_version": format!(
                "{}.{}.{}",
                ash::vk::api_version_major(device.api_version),
                ash::vk::api_version_minor(device.api_version),
                ash::vk::api_version_patch(device.api_version)
            ),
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
