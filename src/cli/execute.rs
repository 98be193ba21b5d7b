//! Running the selected cases: in this process, or in worker processes side by side (the
//! default), each case's validation messages charged to it.

use std::io::Write as _;
use std::time::Duration;

use anyhow::{Context as _, Result};

use reflectbump::conform::{self, Case, CaseResult, Status};
use reflectbump::vk::{Context, DeviceInfo};

use super::conform::{child_args, global_args, ConformArgs};
use crate::{context, context_options, Cli};

/// The command that re-runs a case, for its artefacts.
pub(super) fn rerun_command(cli: &Cli) -> String {
    let mut words = vec!["reflectbump".to_string()];
    words.extend(global_args(cli));
    words.extend(["conform".into(), "--no-isolation".into()]);
    // The driver settings this run had (`--env` or the shell's), so the re-run meets the same
    // driver: a case that failed under LP_PERF=no_linear passes without it.
    for (key, value) in conform::driver_environment() {
        if key != "REFLECTBUMP_DRIVERS" {
            words.extend(["--env".into(), format!("{key}={value}")]);
        }
    }
    let words: Vec<String> = words.iter().map(|w| conform::shell_word(w)).collect();
    words.join(" ")
}

pub(super) fn print(r: &CaseResult) {
    println!("{}", r.line());
    let _ = std::io::stdout().flush();
}

pub(super) fn run_in_process(
    cli: &Cli,
    args: &ConformArgs,
    selected: &[Case],
) -> Result<(Vec<CaseResult>, DeviceInfo)> {
    let ctx = context(cli, true)?;
    let rerun = rerun_command(cli);
    let mut results = Vec::new();
    for case in selected {
        let r = run_with_messages(&ctx, case, &args.out, &rerun, args.repeat);
        print(&r);
        results.push(r);
    }
    Ok((results, ctx.info.clone()))
}

pub(super) fn run_in_workers(
    cli: &Cli,
    args: &ConformArgs,
    selected: &[Case],
) -> Result<(Vec<CaseResult>, DeviceInfo)> {
    // The parent names the device in the reports; only the workers draw.
    let info = reflectbump::vk::device::describe_device(&context_options(cli, true))?;
    println!("device: {} ({})", info.name, info.driver_info);
    for (key, value) in &args.envs {
        println!("env: {key}={value}");
    }
    let exe = std::env::current_exe().context("locate the reflectbump executable")?;
    // The limit is per case, and a repeated case runs `repeat` times before it reports.
    let timeout = Duration::from_secs_f64(args.timeout.max(0.001) * f64::from(args.repeat));
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |n| n as usize,
    );
    let child = child_args(cli, args, &args.out);
    let results = run_in_parallel(&exe, &child, selected, timeout, jobs)?;
    Ok((results, info))
}

/// `jobs` threads, each feeding the next case of the run to its own worker process as that
/// one finishes (the sweeps do not queue behind each other); results come back in case order,
/// whatever order they finish in.
fn run_in_parallel(
    exe: &std::path::Path,
    child: &[String],
    selected: &[Case],
    timeout: Duration,
    jobs: usize,
) -> Result<Vec<CaseResult>> {
    if selected.is_empty() {
        return Ok(Vec::new());
    }
    let queue = conform::CaseQueue::new(selected);
    let done = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs.min(selected.len()))
            .map(|_| {
                scope.spawn(|| {
                    conform::run_isolated(exe, child, &queue, timeout, |i, r| {
                        let mut all = done.lock().unwrap_or_else(|e| e.into_inner());
                        print(&r);
                        all.push((i, r));
                    })
                })
            })
            .collect();
        workers.into_iter().try_for_each(|w| {
            w.join()
                .unwrap_or_else(|_| anyhow::bail!("a worker thread panicked"))
        })
    })?;
    let mut all = done.into_inner().unwrap_or_else(|e| e.into_inner());
    all.sort_by_key(|(i, _)| *i);
    Ok(all.into_iter().map(|(_, r)| r).collect())
}

/// Runs a case and turns validation messages raised during it into a failure of that case.
pub(super) fn run_with_messages(
    ctx: &Context,
    case: &Case,
    out: &std::path::Path,
    rerun: &str,
    repeat: u32,
) -> CaseResult {
    let before = ctx.message_count();
    let mut r = conform::run_repeated(ctx, case, Some(out), rerun, repeat as usize);
    let messages = ctx.message_count() - before;
    if messages > 0 && r.status.is_success() {
        r.status = Status::Fail;
        r.detail = format!("{messages} validation messages (printed on stderr)");
    }
    r
}
