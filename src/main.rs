//! The `reflectbump` command line: parse, call the library, map the outcome to an exit code:
//! 0 all good, 1 a failure or regression, 2 (conform) only unexpected improvements over the
//! baseline, 3 the command could not run (bad input, no driver, no device).

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{bail, Context as _, Result};
use clap::{Parser, Subcommand};

use reflectbump::conform::{self, Case, CaseResult, RunVerdict, Status};
use reflectbump::model::Filter;
use reflectbump::program::{ReflectForm, Technique};
use reflectbump::scene::{Scene, SceneKind};
use reflectbump::texture::NormalFormat;
use reflectbump::vk::{Context, ContextOptions};

#[derive(Parser)]
#[command(
    version,
    about = "Texture-shader reflective bump mapping on Vulkan, checked against a CPU model"
)]
struct Cli {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation (package
    /// vulkan-validationlayers); any message fails the run.
    #[arg(long, global = true)]
    validation: bool,
    /// Device index or name substring (see `reflectbump devices`).
    #[arg(long, global = true)]
    device: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the Vulkan devices with the reason each is taken or left.
    Devices,
    /// Render one scene to a PNG.
    Render {
        /// A built-in scene: quad, sphere, torus or patch.
        #[arg(required_unless_present = "scene_file")]
        scene: Option<String>,
        /// A scene file (TOML) instead of a built-in scene.
        #[arg(long = "scene", value_name = "FILE", conflicts_with = "scene")]
        scene_file: Option<PathBuf>,
        /// per-vertex, offset, offset-scale, dot-texture-2d or reflect.
        #[arg(long, default_value = "reflect")]
        technique: String,
        #[arg(long, default_value = "rgb8", value_parser = parse_format)]
        format: NormalFormat,
        /// Texture filtering: linear or nearest.
        #[arg(long, default_value = "linear", value_parser = parse_filter)]
        sampling: Filter,
        /// Image size, WxH.
        #[arg(long, default_value = "512x512", value_parser = parse_size)]
        size: (u32, u32),
        #[arg(long, default_value = "out/render.png")]
        out: PathBuf,
        /// Also write the stages' probe images (OpenEXR, RGBA32F) into this folder.
        #[arg(long, value_name = "DIR")]
        probes: Option<PathBuf>,
        /// The reflect stage's formulation: division, normalize, division-free or fp16.
        #[arg(long, default_value = "division", value_parser = parse_form)]
        form: ReflectForm,
    },
    /// Write the contact sheet of every scene x technique, and the constant-matrix measurements.
    Gallery {
        #[arg(long, default_value = "out/gallery")]
        out: PathBuf,
        /// Tile size in pixels.
        #[arg(long, default_value_t = 192)]
        tile: u32,
    },
    /// Run the conformance cases on the device against the CPU model.
    Conform(ConformArgs),
    /// Show a scene in a window: drag to turn it, keys to switch technique, format,
    /// formulation, bump scale and probe view (the key map prints at start).
    View {
        /// quad, sphere, torus or patch.
        #[arg(default_value = "torus")]
        scene: String,
        #[arg(long, default_value = "reflect")]
        technique: String,
        #[arg(long, default_value = "hilo16", value_parser = parse_format)]
        format: NormalFormat,
        /// Window size, WxH.
        #[arg(long, default_value = "512x512", value_parser = parse_size)]
        size: (u32, u32),
        /// fifo (every surface has it), mailbox or immediate.
        #[arg(long, default_value = "fifo")]
        present_mode: String,
        /// Commands run one per frame, e.g. "rotate 30; technique offset; screenshot a.png; quit".
        #[arg(long)]
        script: Option<String>,
    },
    /// Measure every technique and variant: GPU time against the floors, error against the
    /// exact reflection, time against resolution; writes a table, JSON, CSV and a plot.
    Bench {
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// A smoke run of a few seconds (256x256, few frames).
        #[arg(long)]
        quick: bool,
        /// Image size of the timed frames, WxH (default 3840x2160).
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
        /// Timed frames per variant.
        #[arg(long)]
        frames: Option<usize>,
    },
}

#[derive(clap::Args)]
struct ConformArgs {
    /// Image size of the built-in cases, WxH.
    #[arg(long, default_value = "256x256", value_parser = parse_size)]
    size: (u32, u32),
    /// Run these scene files (TOML) instead of the built-in cases.
    #[arg(long = "scene", value_name = "FILE")]
    scenes: Vec<PathBuf>,
    /// Print the case names and exit.
    #[arg(long)]
    list: bool,
    /// Only the cases whose name matches this regex.
    #[arg(long, value_name = "REGEX")]
    filter: Option<String>,
    /// Run the K-th of N interleaved parts of the selection (1-based).
    #[arg(long, value_name = "K/N", value_parser = conform::parse_shard)]
    shard: Option<(usize, usize)>,
    /// Results, failures.csv/results.csv and the artefacts of failing cases.
    #[arg(long, default_value = "out/conform")]
    out: PathBuf,
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Expected failures (failures.csv format, `test,status`): they do not fail the run.
    #[arg(long, value_name = "FILE")]
    baseline: Option<PathBuf>,
    /// Seconds a case may run before it is reported as Timeout.
    #[arg(long, default_value_t = 120.0)]
    timeout: f64,
    /// Run the cases in this process (a crash then ends the run).
    #[arg(long)]
    no_isolation: bool,
    /// gtest interface for deqp-runner's gtest-runner: list the cases.
    #[arg(long = "gtest_list_tests")]
    gtest_list_tests: bool,
    /// gtest interface: run these cases (`Suite.test:Suite.test`), printing gtest's lines.
    #[arg(long = "gtest_filter", value_name = "PATTERNS")]
    gtest_filter: Option<String>,
    /// Internal: run the named cases and print one result line each (the isolated child).
    #[arg(long, hide = true)]
    worker: bool,
    #[arg(long = "case", hide = true)]
    cases: Vec<String>,
}

fn parse_format(s: &str) -> Result<NormalFormat, String> {
    NormalFormat::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| format!("unknown normal format {s:?}; the formats are: rgb8, hilo16"))
}

fn parse_form(s: &str) -> Result<ReflectForm, String> {
    ReflectForm::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| {
            format!("unknown formulation {s:?}; they are: division, normalize, division-free, fp16")
        })
}

fn parse_filter(s: &str) -> Result<Filter, String> {
    [Filter::Linear, Filter::Nearest]
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| format!("unknown filter {s:?}; the filters are: linear, nearest"))
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size {s:?} is not WxH with positive integers, e.g. 512x512");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(format!("size {s:?}: width and height must be at least 1"));
    }
    Ok((w, h))
}

fn context(cli: &Cli, verbose: bool) -> Result<Context> {
    Context::new(&ContextOptions {
        validation: cli.validation,
        device: cli.device.clone(),
        verbose,
        window_extensions: Vec::new(),
    })
}

fn run(cli: &Cli) -> Result<u8> {
    match &cli.command {
        Command::Devices => {
            let devices = reflectbump::vk::context::list_devices()?;
            if devices.is_empty() {
                bail!(reflectbump::vk::context::SetupError::NoDevice(
                    "  (none)".into()
                ));
            }
            for (verdict, info) in devices {
                println!("{verdict}");
                if let Some(i) = info {
                    println!(
                        "    Vulkan {}.{}.{}, driver {:?}, timestampPeriod {} ns, {} valid bits, \
                         subPixelPrecisionBits {}, subTexelPrecisionBits {}",
                        ash::vk::api_version_major(i.api_version),
                        ash::vk::api_version_minor(i.api_version),
                        ash::vk::api_version_patch(i.api_version),
                        i.driver_info,
                        i.timestamp_period_ns,
                        i.timestamp_valid_bits,
                        i.sub_pixel_precision_bits,
                        i.sub_texel_precision_bits,
                    );
                }
            }
            Ok(0)
        }
        Command::Render {
            scene,
            scene_file,
            technique,
            format,
            sampling,
            size,
            out,
            probes,
            form,
        } => {
            let scene = match (scene, scene_file) {
                (_, Some(file)) => Scene::load(file)?,
                (Some(name), None) => {
                    let kind = SceneKind::parse(name)?;
                    let mut s =
                        Scene::new(kind, Technique::parse(technique)?, *format, size.0, size.1)?;
                    s.filter = *sampling;
                    s.reflect_form = *form;
                    s
                }
                (None, None) => unreachable!("clap requires one of them"),
            };
            let prepared = reflectbump::Prepared::new(&scene)?;
            let ctx = context(cli, true)?;
            let frame = match probes {
                Some(dir) => {
                    let frame = reflectbump::render_with_probes(&ctx, &prepared)?;
                    for path in reflectbump::report::write_probes(dir, &frame)? {
                        println!("probe -> {}", path.display());
                    }
                    let report = reflectbump::model_frame(&prepared, &ctx.info)
                        .check_probes(frame.probes.as_ref().expect("drawn with probes"));
                    for s in &report.stages {
                        println!(
                            "  stage {:8} checked {:6} max observed {:.3e} observed/allowed {:.3}",
                            s.stage, s.checked, s.max_observed, s.max_ratio
                        );
                    }
                    frame
                }
                None => reflectbump::render(&ctx, &prepared)?,
            };
            reflectbump::report::write_png(out, frame.width, frame.height, &frame.rgba)?;
            println!(
                "{} -> {} ({:.3} GPU ms on {})",
                scene.name(),
                out.display(),
                frame.gpu_ms,
                ctx.info.name
            );
            Ok(u8::from(ctx.message_count() > 0))
        }
        Command::Gallery { out, tile } => {
            if *tile == 0 {
                bail!("--tile must be at least 1 pixel");
            }
            let ctx = context(cli, true)?;
            for line in reflectbump::gallery::write_gallery(&ctx, out, *tile)? {
                println!("{line}");
            }
            Ok(u8::from(ctx.message_count() > 0))
        }
        Command::Conform(args) => conform_command(cli, args),
        Command::View {
            scene,
            technique,
            format,
            size,
            present_mode,
            script,
        } => {
            let kind = SceneKind::parse(scene)?;
            let scene = Scene::new(kind, Technique::parse(technique)?, *format, size.0, size.1)?;
            let present_mode = match present_mode.as_str() {
                "fifo" => ash::vk::PresentModeKHR::FIFO,
                "mailbox" => ash::vk::PresentModeKHR::MAILBOX,
                "immediate" => ash::vk::PresentModeKHR::IMMEDIATE,
                other => {
                    bail!("unknown present mode {other:?}; the modes are fifo, mailbox, immediate")
                }
            };
            let script = match script {
                Some(s) => reflectbump::view::parse_script(s)?,
                None => Vec::new(),
            };
            let messages = reflectbump::view::run(reflectbump::view::ViewOptions {
                scene,
                present_mode,
                script,
                validation: cli.validation,
                device: cli.device.clone(),
            })?;
            if messages > 0 {
                eprintln!("{messages} validation messages");
            }
            Ok(u8::from(messages > 0))
        }
        Command::Bench {
            out,
            quick,
            size,
            frames,
        } => {
            let mut o = if *quick {
                reflectbump::bench::BenchOptions::quick()
            } else {
                reflectbump::bench::BenchOptions::full()
            };
            if let Some((w, h)) = size {
                (o.width, o.height) = (*w, *h);
            }
            if let Some(n) = frames {
                if *n == 0 {
                    bail!("--frames must be at least 1");
                }
                o.frames = *n;
            }
            let ctx = context(cli, true)?;
            reflectbump::check_size(o.width, o.height, &ctx.info)?;
            let bar = indicatif::ProgressBar::new(1);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")
                    .expect("valid progress template"),
            );
            let report = reflectbump::bench::run(&ctx, &o, |what, done, total| {
                bar.set_length(total);
                bar.set_position(done);
                bar.set_message(what.to_string());
            })?;
            bar.finish_and_clear();
            print!("{}", report.table());
            report.write(out)?;
            println!(
                "report -> {} (bench.json, frames.csv, speed-vs-error.png/.svg)",
                out.display()
            );
            Ok(u8::from(ctx.message_count() > 0))
        }
    }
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

/// The arguments a worker needs to rebuild the same case list.
fn child_args(cli: &Cli, args: &ConformArgs) -> Vec<String> {
    let mut out = Vec::new();
    if cli.validation {
        out.push("--validation".into());
    }
    if let Some(d) = &cli.device {
        out.push(format!("--device={d}"));
    }
    out.push("conform".into());
    out.push(format!("--size={}x{}", args.size.0, args.size.1));
    out.push(format!("--out={}", args.out.display()));
    for s in &args.scenes {
        out.push(format!("--scene={}", s.display()));
    }
    out
}

/// The command that re-runs a case, for its artefacts.
fn rerun_command(cli: &Cli) -> String {
    let mut cmd = String::from("reflectbump");
    if cli.validation {
        cmd.push_str(" --validation");
    }
    cmd.push_str(" conform --no-isolation");
    cmd
}

fn conform_command(cli: &Cli, args: &ConformArgs) -> Result<u8> {
    let all = cases(args)?;
    if args.gtest_list_tests {
        // gtest's list format: a `Suite.` line, then its tests indented.
        let mut suites: std::collections::BTreeMap<String, Vec<String>> = Default::default();
        for c in &all {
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

    let print = |r: &CaseResult| {
        println!("{}", r.line());
        let _ = std::io::stdout().flush();
    };
    let (results, device) = if args.no_isolation {
        let ctx = context(cli, true)?;
        let rerun = rerun_command(cli);
        let mut results = Vec::new();
        for case in &selected {
            let r = run_with_messages(&ctx, case, &args.out, &rerun);
            print(&r);
            results.push(r);
        }
        (results, ctx.info.clone())
    } else {
        // The parent holds a context too: it names the device in the reports.
        let ctx = context(cli, true)?;
        println!("device: {} ({})", ctx.info.name, ctx.info.driver_info);
        let exe = std::env::current_exe().context("locate the reflectbump executable")?;
        let timeout = Duration::from_secs_f64(args.timeout.max(0.001));
        let results =
            conform::run_isolated(&exe, &child_args(cli, args), &selected, timeout, print)?;
        (results, ctx.info.clone())
    };

    conform::write_csvs(&args.out, &results)?;
    if let Some(path) = &args.json {
        conform::write_json(path, &device, &results)?;
    }
    if let Some(path) = &args.junit {
        conform::write_junit(path, &results)?;
    }
    let mut counts: std::collections::BTreeMap<Status, usize> = Default::default();
    for r in &results {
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
    Ok(match conform::verdict(&results, &baseline) {
        RunVerdict::Good => 0,
        RunVerdict::Regression => 1,
        RunVerdict::UnexpectedImprovement => 2,
    })
}

/// Runs a case and turns validation messages raised during it into a failure of that case.
fn run_with_messages(ctx: &Context, case: &Case, out: &std::path::Path, rerun: &str) -> CaseResult {
    let before = ctx.message_count();
    let mut r = conform::run_case(ctx, case, Some(out), rerun);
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

fn worker(cli: &Cli, args: &ConformArgs, all: Vec<Case>) -> Result<u8> {
    let ctx = context(cli, false)?;
    let rerun = rerun_command(cli);
    for name in &args.cases {
        let r = run_with_messages(&ctx, find(&all, name)?, &args.out, &rerun);
        let line = format!("{}{}\n", conform::RESULT_PREFIX, serde_json::to_string(&r)?);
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
        let r = run_with_messages(&ctx, case, &args.out, &rerun);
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(3)
        }
    }
}
