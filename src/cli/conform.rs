//! `reflectbump conform`: select the cases, run them (isolated in worker processes by
//! default, repeated with `--repeat`, under each driver configuration of `--matrix`), report
//! them and map the run to an exit code. Also the two faces the harness shows other tools: the
//! gtest interface for deqp-runner's gtest-runner, and the worker a parent spawns.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context as _, Result};

use reflectbump::conform::{self, Case, CaseResult, RunVerdict, Status};
use reflectbump::vk::shaders::Overrides;
use reflectbump::vk::{Context, DeviceInfo};

use super::parse;
use crate::{context, context_options, Cli};

#[derive(clap::Args)]
pub struct ConformArgs {
    /// Image size of the built-in cases, WxH.
    #[arg(long, default_value = "256x256", value_parser = parse::size)]
    pub(super) size: (u32, u32),
    /// Run these scene files (TOML) instead of the built-in cases.
    #[arg(long = "scene", value_name = "FILE")]
    pub(super) scenes: Vec<PathBuf>,
    /// Print the case names and exit.
    #[arg(long)]
    list: bool,
    /// Only the cases whose name matches this regex.
    #[arg(long, value_name = "REGEX")]
    pub(super) filter: Option<String>,
    /// Run the K-th of N interleaved parts of the selection (1-based).
    #[arg(long, value_name = "K/N", value_parser = conform::parse_shard)]
    pub(super) shard: Option<(usize, usize)>,
    /// Results, failures.csv/results.csv and the artefacts of failing cases.
    #[arg(long, default_value = "out/conform")]
    pub(super) out: PathBuf,
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Expected failures (failures.csv format, `test,status`): they do not fail the run.
    #[arg(long, value_name = "FILE")]
    baseline: Option<PathBuf>,
    /// Seconds a case may run before it is reported as Timeout.
    #[arg(long, default_value_t = 120.0)]
    pub(super) timeout: f64,
    /// Run the cases in this process (a crash then ends the run).
    #[arg(long)]
    no_isolation: bool,
    /// Worker processes running cases side by side (default: one per CPU, as deqp-runner);
    /// each takes the next case as it finishes, and the reports keep the case order.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    jobs: Option<u32>,
    /// Run each case N times and compare images, verdicts and figures bit for bit: a case
    /// that changes is a Flake, its differing images saved under OUT/<case>/flake/.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(super) repeat: u32,
    /// Set an environment variable for the driver, in this process before the Vulkan loader
    /// starts and in every worker (repeatable), e.g. --env LP_NATIVE_VECTOR_WIDTH=128.
    #[arg(long = "env", value_name = "KEY=VALUE", value_parser = parse_env)]
    envs: Vec<(String, String)>,
    /// Run the whole selection under each driver configuration of this TOML file (name,
    /// environment, baseline), each into OUT/<name>/, and write OUT/matrix.md.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["no_isolation", "envs", "baseline"])]
    matrix: Option<PathBuf>,
    /// Shrink each failing scene case to the smallest scene that still fails at the same
    /// stage (explicit vertices, the fewest triangles, a few pixels, smaller textures) and
    /// write it as OUT/<case>/minimal.toml.
    #[arg(long, conflicts_with = "matrix")]
    reduce: bool,
    /// gtest interface for deqp-runner's gtest-runner: list the cases.
    #[arg(long = "gtest_list_tests")]
    gtest_list_tests: bool,
    /// gtest interface: run these cases (`Suite.test:Suite.test`), printing gtest's lines.
    #[arg(long = "gtest_filter", value_name = "PATTERNS")]
    gtest_filter: Option<String>,
    /// Internal: run the cases named on stdin (or by --case) and print one result line each
    /// (the isolated child).
    #[arg(long, hide = true)]
    worker: bool,
    #[arg(long = "case", hide = true)]
    cases: Vec<String>,
}

fn cases(args: &ConformArgs) -> Result<Vec<Case>> {
    if args.scenes.is_empty() {
        Ok(conform::case_tree(args.size.0, args.size.1))
    } else {
        args.scenes
            .iter()
            .map(|p| conform::case_from_file(p))
            .collect()
    }
}

/// The arguments a child `conform` needs to rebuild the same case list, writing into `out_dir`
/// (a worker, or a driver configuration of `--matrix`).
pub(super) fn child_args(cli: &Cli, args: &ConformArgs, out_dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    out.extend(global_args(cli));
    out.push("conform".into());
    out.push(format!("--size={}x{}", args.size.0, args.size.1));
    out.push(format!("--out={}", out_dir.display()));
    for s in &args.scenes {
        out.push(format!("--scene={}", s.display()));
    }
    out.push(format!("--repeat={}", args.repeat));
    out
}

/// The global options as a child or a re-run needs them: validation, its layer, the device and
/// the features left off.
fn global_args(cli: &Cli) -> Vec<String> {
    let mut out = Vec::new();
    if cli.validation {
        out.push("--validation".into());
    }
    if let Some(l) = &cli.validation_layer {
        out.push(format!("--validation-layer={l}"));
    }
    if let Some(d) = &cli.device {
        out.push(format!("--device={d}"));
    }
    for f in &cli.disabled_features {
        out.push(format!("--disable-feature={f}"));
    }
    out
}

/// The command that re-runs a case, for its artefacts.
fn rerun_command(cli: &Cli) -> String {
    let mut cmd = String::from("reflectbump");
    for a in global_args(cli) {
        cmd.push(' ');
        cmd.push_str(&a);
    }
    cmd.push_str(" conform --no-isolation");
    cmd
}

fn parse_env(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.is_empty() && !k.contains(char::is_whitespace) => {
            Ok((k.to_string(), v.to_string()))
        }
        _ => Err(format!(
            "--env {s:?} is not KEY=VALUE, e.g. --env LP_NATIVE_VECTOR_WIDTH=128"
        )),
    }
}

/// gtest's list format: a `Suite.` line, then its tests indented.
fn gtest_list(all: &[Case]) {
    let mut suites: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for c in all {
        let g = conform::gtest_name(&c.name);
        let (suite, test) = g.split_once('.').unwrap_or((&g, ""));
        suites
            .entry(suite.to_string())
            .or_default()
            .push(test.to_string());
    }
    for (suite, tests) in suites {
        println!("{suite}.");
        for t in tests {
            println!("  {t}");
        }
    }
}

pub fn conform_command(cli: &Cli, args: &ConformArgs) -> Result<u8> {
    for (key, value) in &args.envs {
        // Before any Vulkan call, with no other thread running yet: the driver reads its
        // settings when the loader opens it, and the workers inherit them.
        std::env::set_var(key, value);
    }
    if let Some(file) = &args.matrix {
        return super::matrix::run(cli, args, file);
    }
    let all = cases(args)?;
    if args.gtest_list_tests {
        gtest_list(&all);
        return Ok(0);
    }
    if let Some(patterns) = &args.gtest_filter {
        return gtest_run(cli, args, all, patterns);
    }
    if args.worker {
        return worker(cli, args, all);
    }
    let selected = conform::select(all, args.filter.as_deref(), args.shard)?;
    if args.list {
        for c in &selected {
            println!("{}", c.name);
        }
        return Ok(0);
    }
    if selected.is_empty() {
        bail!(
            "no case matches the --filter / --shard selection (see `reflectbump conform --list`)"
        );
    }
    let baseline = match &args.baseline {
        Some(p) => conform::read_baseline(p)?,
        None => Default::default(),
    };

    let shaders = print_overrides()?;
    let (results, device) = if args.no_isolation {
        run_in_process(cli, args, &selected)?
    } else {
        run_in_workers(cli, args, &selected)?
    };
    write_reports(args, &device, &results, shaders.as_ref())?;
    if args.reduce {
        reduce_failures(cli, args, &selected, &results)?;
    }
    Ok(match conform::verdict(&results, &baseline) {
        RunVerdict::Good => 0,
        RunVerdict::Regression => 1,
        RunVerdict::UnexpectedImprovement => 2,
    })
}

/// `--reduce`: each failing scene case's minimal reproduction, beside its other artefacts.
fn reduce_failures(
    cli: &Cli,
    args: &ConformArgs,
    selected: &[Case],
    results: &[CaseResult],
) -> Result<()> {
    let ctx = context(cli, true)?;
    for (case, result) in selected.iter().zip(results) {
        let Some(reduced) = conform::reduce(&ctx, case, result)? else {
            continue;
        };
        let dir = args.out.join(&case.name);
        std::fs::create_dir_all(&dir).with_context(|| format!("create {}", dir.display()))?;
        let path = dir.join("minimal.toml");
        let header = format!(
            "# The smallest scene found that still fails {} at stage {} ({} runs of `conform \
             --reduce`).\n# Re-run: {} --scene {}\n",
            case.name,
            reduced.stage,
            reduced.runs,
            rerun_command(cli),
            path.display()
        );
        std::fs::write(&path, header + &reduced.scene.to_toml()?)
            .with_context(|| format!("write {}", path.display()))?;
        println!(
            "reduced {}: stage {}, {} triangle(s), {}x{} pixels, textures normal {} cube {} env {}, {} runs -> {}",
            case.name,
            reduced.stage,
            reduced.triangles(),
            reduced.scene.width,
            reduced.scene.height,
            reduced.scene.normal_map_size,
            reduced.scene.cube_size,
            reduced.scene.env_map_size,
            reduced.runs,
            path.display()
        );
    }
    Ok(())
}

fn print(r: &CaseResult) {
    println!("{}", r.line());
    let _ = std::io::stdout().flush();
}

/// Which modules `REFLECTBUMP_SPIRV_DIR` replaces, read once for the run and its JSON; a
/// misnamed file stops the run (exit 3).
fn print_overrides() -> Result<Option<Overrides>> {
    let overrides = reflectbump::vk::shaders::overridden_modules()?;
    if let Some(o) = &overrides {
        println!(
            "shaders: {} modules replaced from {}={}: {}",
            o.replaced.len(),
            reflectbump::vk::shaders::SPIRV_DIR_VAR,
            o.dir.display(),
            o.replaced.join(", ")
        );
        if !o.identical.is_empty() {
            println!(
                "shaders: identical to the embedded module, so replacing nothing: {}",
                o.identical.join(", ")
            );
        }
    }
    Ok(overrides)
}

fn run_in_process(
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

fn run_in_workers(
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

/// results.csv and failures.csv, the JSON and JUnit files asked for, and the summary line.
fn write_reports(
    args: &ConformArgs,
    device: &DeviceInfo,
    results: &[CaseResult],
    shaders: Option<&Overrides>,
) -> Result<()> {
    conform::write_csvs(&args.out, results)?;
    if let Some(path) = &args.json {
        conform::write_json(path, device, results, shaders)?;
    }
    if let Some(path) = &args.junit {
        conform::write_junit(path, results)?;
    }
    let mut counts: std::collections::BTreeMap<Status, usize> = Default::default();
    for r in results {
        *counts.entry(r.status).or_default() += 1;
    }
    let summary: Vec<String> = counts
        .iter()
        .map(|(s, n)| format!("{} {n}", s.name()))
        .collect();
    println!(
        "{} cases: {}; results in {}",
        results.len(),
        summary.join(", "),
        args.out.display()
    );
    Ok(())
}

/// Runs a case and turns validation messages raised during it into a failure of that case.
fn run_with_messages(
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

fn find<'a>(all: &'a [Case], name: &str) -> Result<&'a Case> {
    all.iter()
        .find(|c| c.name == name)
        .with_context(|| format!("no case named {name:?} (see `reflectbump conform --list`)"))
}

/// The isolated child: runs the cases named on stdin, one a line (or by `--case`), until its
/// input ends, printing one result line each.
fn worker(cli: &Cli, args: &ConformArgs, all: Vec<Case>) -> Result<u8> {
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

fn gtest_run(cli: &Cli, args: &ConformArgs, all: Vec<Case>, patterns: &str) -> Result<u8> {
    let wanted: Vec<String> = patterns
        .split(':')
        .filter(|p| !p.is_empty())
        .map(conform::dotted_name)
        .collect();
    let selected: Vec<&Case> = wanted
        .iter()
        .map(|n| find(&all, n))
        .collect::<Result<_>>()?;
    let ctx = context(cli, false)?;
    let rerun = rerun_command(cli);
    let mut any_failed = false;
    for case in selected {
        let g = conform::gtest_name(&case.name);
        println!("[ RUN      ] {g}");
        let _ = std::io::stdout().flush();
        let r = run_with_messages(&ctx, case, &args.out, &rerun, args.repeat);
        let ms = (r.duration_s * 1000.0).round();
        match r.status {
            Status::Pass | Status::QualityWarning => println!("[       OK ] {g} ({ms} ms)"),
            Status::NotSupported => println!("[  SKIPPED ] {g} ({ms} ms)"),
            _ => {
                any_failed = true;
                // gtest-runner reads the first `[ ... ]` line after RUN as the status.
                println!("{}: {}", r.status.name(), r.detail.replace(['[', ']'], "|"));
                println!("[  FAILED  ] {g} ({ms} ms)");
            }
        }
        let _ = std::io::stdout().flush();
    }
    Ok(u8::from(any_failed))
}
