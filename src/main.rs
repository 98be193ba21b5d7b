//! The `reflectbump` command line: parse, call the library, map the outcome to an exit code:
//! 0 all good, 1 a failure or regression, 2 (conform) only unexpected improvements over the
//! baseline, 3 the command could not run (bad input, no driver, no device). Each subcommand
//! lives in `src/cli/`.

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

use reflectbump::vk::{Context, ContextOptions};

mod cli;

#[derive(Parser)]
#[command(
    version,
    about = "Texture-shader reflective bump mapping on Vulkan, checked against a CPU model"
)]
pub(crate) struct Cli {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation (package
    /// vulkan-validationlayers); any message fails the run.
    #[arg(long, global = true)]
    pub(crate) validation: bool,
    /// The Khronos validation layer `--validation` loads (implies it): `system` (the
    /// vulkan-validationlayers package, the default), `current` (Chromium's newer build that
    /// `bash .ci/install-deps` unpacks), or a folder holding a layer manifest.
    #[arg(
        long = "validation-layer",
        value_name = "current|system|DIR",
        global = true
    )]
    pub(crate) validation_layer: Option<String>,
    /// Device index or name substring (see `reflectbump devices`); `--device SwiftShader`
    /// takes the second driver `bash .ci/install-deps` installs. `bench` takes it twice to
    /// time two devices side by side.
    #[arg(long, global = true)]
    pub(crate) device: Vec<String>,
    /// Leave an optional device feature off even where the device has it (shaderFloat16,
    /// pipelineStatisticsQuery, vertexPipelineStoresAndAtomics; repeatable): the cases that
    /// need it report NotSupported.
    #[arg(long = "disable-feature", value_name = "NAME", global = true)]
    pub(crate) disabled_features: Vec<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the Vulkan devices with the reason each is taken or left.
    Devices,
    /// Render one scene to a PNG.
    Render(cli::render::RenderArgs),
    /// Write the contact sheet of every scene x technique, and the constant-matrix measurements.
    Gallery(cli::render::GalleryArgs),
    /// Run the conformance cases on the device against the CPU model.
    Conform(Box<cli::conform::ConformArgs>),
    /// Show a scene in a window: drag to turn it, keys to switch technique, format,
    /// formulation, bump scale and probe view (the key map prints at start).
    View(cli::view::ViewArgs),
    /// Measure every technique and variant: GPU time against the floors, error against the
    /// exact reflection, time against resolution; writes a table, JSON, CSV and a plot.
    Bench(cli::bench::BenchArgs),
    /// Write the results page of a `conform --out` folder again, or compare two (OLD NEW):
    /// what broke, was fixed, flaked or moved, as a page; exit 1 when NEW regressed.
    Report(cli::report::ReportArgs),
}

/// The context every subcommand draws with, as the global options ask for it.
pub(crate) fn context(cli: &Cli, verbose: bool) -> Result<Context> {
    Context::new(&context_options(cli, verbose))
}

pub(crate) fn context_options(cli: &Cli, verbose: bool) -> ContextOptions {
    ContextOptions {
        validation: cli.validation,
        device: cli.device.first().cloned(),
        verbose,
        window_extensions: Vec::new(),
        disabled_features: cli.disabled_features.clone(),
    }
}

fn run(cli: &Cli) -> Result<u8> {
    if cli.device.len() > 1 && !matches!(cli.command, Command::Bench(_)) {
        anyhow::bail!(
            "--device is given {} times; only `bench` takes two devices (--device A --device B)",
            cli.device.len()
        );
    }
    let adversary = cli.device.iter().any(|d| d.starts_with("adversary:"));
    if adversary && matches!(cli.command, Command::Bench(_) | Command::View(_)) {
        anyhow::bail!(
            "--device adversary:SEED draws in software without timestamps or a window;              `conform` and `render` take it, `bench` and `view` need a Vulkan device"
        );
    }
    match &cli.command {
        Command::Devices => cli::devices::run(),
        Command::Render(args) => cli::render::run(cli, args),
        Command::Gallery(args) => cli::render::gallery(cli, args),
        Command::Conform(args) => cli::conform::conform_command(cli, args),
        Command::View(args) => cli::view::run(cli, args),
        Command::Bench(args) => cli::bench::run(cli, args),
        Command::Report(args) => cli::report::report_command(args),
    }
}

fn main() -> ExitCode {
    // Bad arguments are bad input (exit 3), not clap's usual 2, which `conform` uses for
    // "only unexpected improvements"; --help and --version are no error.
    let mut cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 3 } else { 0 });
        }
    };
    // Before any Vulkan call and any thread: the loader reads both when it starts, and every
    // worker inherits them.
    reflectbump::vk::drivers::register_swiftshader();
    if let Some(layer) = &cli.validation_layer {
        if let Err(e) = reflectbump::vk::drivers::select_validation_layer(layer) {
            eprintln!("error: {e:#}");
            return ExitCode::from(3);
        }
        cli.validation = true;
    }
    match run(&cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(3)
        }
    }
}
