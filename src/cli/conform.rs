//! `reflectbump conform`: select the cases (src/cli/select.rs), run them (src/cli/execute.rs:
//! isolated in worker processes by default, repeated with `--repeat`; under each driver
//! configuration of `--matrix`, src/cli/matrix.rs), report them and map the run to an exit
//! code. The gtest face and the worker are in src/cli/faces.rs.

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};

use reflectbump::conform::{self, Case, CaseResult, Expectations, RunVerdict, Status};
use reflectbump::vk::shaders::Overrides;

use super::execute::{rerun_command, run_in_process, run_in_workers};
use super::faces;
use super::parse;
use crate::{context, Cli};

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
    pub(super) list: bool,
    #[command(flatten)]
    pub(super) select: super::select::SelectArgs,
    /// The run's folder: results.csv and failures.csv (deqp-runner's), run.json,
    /// cases.json, index.html, and a folder per case that does not pass (log.txt, images,
    /// probes, scene).
    #[arg(long, default_value = "out/conform")]
    pub(super) out: PathBuf,
    /// Also write the report as JSON here: the device and every case's figures.
    #[arg(long, value_name = "FILE")]
    pub(super) json: Option<PathBuf>,
    /// Also write the results as JUnit XML here, for CI systems that read it.
    #[arg(long, value_name = "FILE")]
    pub(super) junit: Option<PathBuf>,
    /// Expected results in deqp-runner's `test,Status` form (a failures.csv of an earlier run,
    /// of this runner or gtest-runner): a case failing as listed does not fail the run.
    #[arg(long, value_name = "FILE")]
    pub(super) baseline: Option<PathBuf>,
    /// Write OUT/<case>/log.txt for every case, not only for those that do not pass.
    #[arg(long)]
    pub(super) log_all: bool,
    /// Seconds a case may run before it is reported as Timeout.
    #[arg(long, default_value_t = 120.0)]
    pub(super) timeout: f64,
    /// Run the cases in this process (a crash then ends the run).
    #[arg(long)]
    pub(super) no_isolation: bool,
    /// Worker processes running cases side by side (default: one per CPU, as deqp-runner);
    /// each takes the next case as it finishes, and the reports keep the case order.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub(super) jobs: Option<u32>,
    /// Run each case N times and compare images, verdicts and figures bit for bit: a case
    /// that changes is a Flake, its differing images saved under OUT/<case>/flake/.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(super) repeat: u32,
    /// Set an environment variable for the driver, in this process before the Vulkan loader
    /// starts and in every worker (repeatable), e.g. --env LP_NATIVE_VECTOR_WIDTH=128.
    #[arg(long = "env", value_name = "KEY=VALUE", value_parser = parse_env)]
    pub(super) envs: Vec<(String, String)>,
    /// Run the whole selection under each driver configuration of this TOML file (name,
    /// environment, baseline), each into OUT/<name>/, and write OUT/matrix.md.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["no_isolation", "envs", "baseline"])]
    pub(super) matrix: Option<PathBuf>,
    /// Shrink each failing scene case to the smallest scene that still fails at the same
    /// stage (explicit vertices, the fewest triangles, a few pixels, smaller textures) and
    /// write it as OUT/<case>/minimal.toml.
    #[arg(long, conflicts_with = "matrix")]
    pub(super) reduce: bool,
    /// gtest interface for deqp-runner's gtest-runner: list the cases.
    #[arg(long = "gtest_list_tests")]
    pub(super) gtest_list_tests: bool,
    /// gtest interface: run these cases (`Suite.test:Suite.test`), printing gtest's lines.
    #[arg(long = "gtest_filter", value_name = "PATTERNS")]
    pub(super) gtest_filter: Option<String>,
    /// Internal: run the cases named on stdin (or by --case) and print one result line each
    /// (the isolated child).
    #[arg(long, hide = true)]
    pub(super) worker: bool,
    #[arg(long = "case", hide = true)]
    pub(super) cases: Vec<String>,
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
pub(super) fn global_args(cli: &Cli) -> Vec<String> {
    let mut out = Vec::new();
    if cli.validation {
        out.push("--validation".into());
    }
    if let Some(l) = &cli.validation_layer {
        out.push(format!("--validation-layer={l}"));
    }
    for d in &cli.device {
        out.push(format!("--device={d}"));
    }
    for f in &cli.disabled_features {
        out.push(format!("--disable-feature={f}"));
    }
    out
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
    if let Some(patterns) = &args.gtest_filter {
        return faces::gtest_run(cli, args, all, patterns);
    }
    if args.worker {
        return faces::worker(cli, args, all);
    }
    let selection = args.select.selection();
    let listed = selection.listed(all)?;
    if args.gtest_list_tests {
        faces::gtest_list(&listed);
        return Ok(0);
    }
    let selected = selection.select(listed)?;
    if args.list {
        for c in &selected {
            println!("{}", c.name);
        }
        return Ok(0);
    }
    if selected.is_empty() {
        bail!("no case matches the selection options (see `reflectbump conform --list`)");
    }
    run_selected(cli, args, &selected)
}

/// Runs the selection (its `--skips` cases reported Skip, not run), writes every report and
/// maps the verdict against the baseline and flakes to the exit code.
fn run_selected(cli: &Cli, args: &ConformArgs, selected: &[Case]) -> Result<u8> {
    let expected = Expectations {
        baseline: match &args.baseline {
            Some(p) => conform::read_baseline(p)?,
            None => Default::default(),
        },
        flakes: conform::read_patterns(&args.select.flakes, "--flakes")?,
    };
    let skips = conform::read_patterns(&args.select.skips, "--skips")?;
    let skipped = |c: &Case| skips.as_ref().is_some_and(|s| s.is_match(&c.name));
    let to_run: Vec<Case> = selected.iter().filter(|c| !skipped(c)).cloned().collect();

    let clock = super::reports::Clock::start();
    let shaders = print_overrides()?;
    let (ran, device) = if args.no_isolation {
        run_in_process(cli, args, &to_run)?
    } else {
        run_in_workers(cli, args, &to_run)?
    };
    let mut ran = ran.into_iter();
    let results: Vec<CaseResult> = selected
        .iter()
        .map(|c| match skipped(c) {
            true => CaseResult::without_figures(
                &c.name,
                Status::NotSupported,
                "not run: matches a --skips pattern".into(),
            ),
            false => ran.next().expect("a result for every case run"),
        })
        .collect();
    if args.reduce {
        reduce_failures(cli, args, selected, &results)?;
    }
    let run = super::reports::Run {
        device: &device,
        results: &results,
        expected: &expected,
        shaders: shaders.as_ref(),
        clock,
    };
    super::reports::write_reports(cli, args, &run)?;
    Ok(match conform::verdict(&results, &expected) {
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
