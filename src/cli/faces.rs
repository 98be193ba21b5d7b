//! The two faces `conform` shows other processes: gtest's, for deqp-runner's gtest-runner,
//! and the worker a parent `conform` feeds case names to.

use std::io::Write as _;

use anyhow::{Context as _, Result};

use reflectbump::conform::{self, Case, Status};

use super::conform::ConformArgs;
use super::execute::{rerun_command, run_with_messages};
use super::reports::{run_info, Clock};
use crate::{context, Cli};

/// `--gtest_list_tests`: the listed cases (caselist, `--filter`, `--exclude`) in gtest's
/// format, their names whole (src/conform/gtest.rs says how).
pub(super) fn gtest_list(listed: &[Case]) {
    print!(
        "{}",
        conform::gtest_list(listed.iter().map(|c| c.name.as_str()))
    );
}

pub(super) fn find<'a>(all: &'a [Case], name: &str) -> Result<&'a Case> {
    all.iter()
        .find(|c| c.name == name)
        .with_context(|| format!("no case named {name:?} (see `reflectbump conform --list`)"))
}

/// `--gtest_filter=A:B`: runs the named cases in this process, printing gtest's lines; a
/// case that does not pass leaves its log.txt in `--out` as in a native run.
pub(super) fn gtest_run(
    cli: &Cli,
    args: &ConformArgs,
    all: Vec<Case>,
    patterns: &str,
) -> Result<u8> {
    let selected: Vec<&Case> = patterns
        .split(':')
        .filter(|p| !p.is_empty())
        .map(|n| find(&all, n))
        .collect::<Result<_>>()?;
    let ctx = context(cli, false)?;
    let rerun = rerun_command(cli);
    let clock = Clock::start();
    let mut any_failed = false;
    for case in selected {
        let name = &case.name;
        println!("[ RUN      ] {name}");
        let _ = std::io::stdout().flush();
        let r = run_with_messages(&ctx, case, &args.out, &rerun, args.repeat);
        if r.status != Status::Pass {
            // gtest-runner keeps the console; the case's own log goes beside its artefacts.
            let records = conform::records(std::slice::from_ref(&r), &Default::default());
            let info = run_info(&ctx.info, &records, None, &clock)?;
            conform::write_case_log(&args.out, &records[0], &info, &rerun)?;
        }
        let ms = (r.duration_s * 1000.0).round();
        match r.status {
            Status::Pass | Status::QualityWarning => println!("[       OK ] {name} ({ms} ms)"),
            Status::NotSupported => println!("[  SKIPPED ] {name} ({ms} ms)"),
            _ => {
                any_failed = true;
                // gtest-runner reads the first `[ ... ]` line after RUN as the status.
                println!("{}: {}", r.status.name(), r.detail.replace(['[', ']'], "|"));
                println!("[  FAILED  ] {name} ({ms} ms)");
            }
        }
        let _ = std::io::stdout().flush();
    }
    Ok(u8::from(any_failed))
}

/// The isolated child: runs the cases named on stdin, one a line (or by `--case`), until its
/// input ends, printing one result line each.
pub(super) fn worker(cli: &Cli, args: &ConformArgs, all: Vec<Case>) -> Result<u8> {
    use std::io::BufRead as _;
    let ctx = context(cli, false)?;
    let rerun = rerun_command(cli);
    let names: Box<dyn Iterator<Item = String>> = if args.cases.is_empty() {
        Box::new(std::io::stdin().lock().lines().map_while(Result::ok))
    } else {
        Box::new(args.cases.clone().into_iter())
    };
    for name in names {
        let name = name.as_str();
        let r = run_with_messages(&ctx, find(&all, name)?, &args.out, &rerun, args.repeat);
        let json = if conform::garbles(name) {
            "{\"name\": garbled by the injected fault".to_string()
        } else {
            serde_json::to_string(&r)?
        };
        let line = format!("{}{json}\n", conform::RESULT_PREFIX);
        // A parent that has gone (killed, or done with us) closes the pipe: stop quietly.
        let mut out = std::io::stdout().lock();
        if out
            .write_all(line.as_bytes())
            .and_then(|()| out.flush())
            .is_err()
        {
            return Ok(1);
        }
    }
    let live = ctx.live_allocations();
    if live > 0 {
        eprintln!("gpu-allocator: {live} allocations still live at the end of the run");
        return Ok(1);
    }
    Ok(0)
}
