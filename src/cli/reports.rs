//! A `conform` run's files: results.csv and failures.csv, run.json and cases.json, a
//! log.txt per case that does not pass, index.html, the JSON and JUnit files asked for, and
//! the summary line.

use std::time::{Instant, SystemTime};

use anyhow::Result;

use reflectbump::conform::{self, CaseResult, Expectations, RunInfo, Status};
use reflectbump::vk::shaders::Overrides;
use reflectbump::vk::DeviceInfo;

use super::conform::ConformArgs;
use super::execute::rerun_command;
use crate::Cli;

/// When the run began, by the wall clock (run.json) and by a monotonic one (its length).
pub(super) struct Clock {
    started: Instant,
    unix_s: u64,
}

impl Clock {
    pub(super) fn start() -> Clock {
        let unix_s = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Clock {
            started: Instant::now(),
            unix_s,
        }
    }
}

/// What a finished run hands its reports.
pub(super) struct Run<'a> {
    pub device: &'a DeviceInfo,
    pub results: &'a [CaseResult],
    pub expected: &'a Expectations,
    pub shaders: Option<&'a Overrides>,
    pub clock: Clock,
}

pub(super) fn write_reports(cli: &Cli, args: &ConformArgs, run: &Run) -> Result<()> {
    let out = &args.out;
    conform::write_csvs(out, run.results, run.expected)?;
    if let Some(path) = &args.json {
        conform::write_json(path, run.device, run.results, run.shaders)?;
    }
    if let Some(path) = &args.junit {
        conform::write_junit(path, run.results)?;
    }
    let records = conform::records(run.results, run.expected);
    let info = run_info(run.device, &records, run.shaders, &run.clock)?;
    conform::write_run_files(out, &info, &records)?;
    let rerun = rerun_command(cli);
    for record in &records {
        if args.log_all || record.result.status != Status::Pass {
            conform::write_case_log(out, record, &info, &rerun)?;
        }
    }
    let page = conform::Page {
        title: format!("reflectbump conform: {}", out.display()),
        about: conform::about_run(&info),
        rows: conform::run_rows(&records),
    };
    conform::write_page(out, &page)?;
    print_summary(run.results, &info, out);
    Ok(())
}

/// What produced the run, for run.json and each log.txt.
pub(super) fn run_info(
    device: &DeviceInfo,
    records: &[conform::CaseRecord],
    shaders: Option<&Overrides>,
    clock: &Clock,
) -> Result<RunInfo> {
    Ok(RunInfo {
        tool: conform::Tool::this(),
        device: conform::DeviceRecord::of(device),
        validation_layer: device.validation_layer.clone(),
        command_line: std::env::args().collect(),
        environment: conform::driver_environment(),
        cases: records.len(),
        counts: conform::count_words(records),
        started_unix_s: clock.unix_s,
        wall_s: clock.started.elapsed().as_secs_f64(),
        shaders: shaders.map(serde_json::to_value).transpose()?,
    })
}

/// The CTS words' counts and results.csv's.
fn print_summary(results: &[CaseResult], info: &RunInfo, out: &std::path::Path) {
    let mut counts: std::collections::BTreeMap<Status, usize> = Default::default();
    for r in results {
        *counts.entry(r.status).or_default() += 1;
    }
    let cts: Vec<String> = counts
        .iter()
        .map(|(s, n)| format!("{} {n}", s.name()))
        .collect();
    let words: Vec<String> = info
        .counts
        .iter()
        .map(|(w, n)| format!("{w} {n}"))
        .collect();
    println!(
        "{} cases: {}; results.csv: {}; results in {} (index.html)",
        results.len(),
        cts.join(", "),
        words.join(", "),
        out.display()
    );
}
