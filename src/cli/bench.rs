//! `reflectbump bench`: every technique and variant timed against the floors, with its error.

use std::path::PathBuf;

use anyhow::{bail, Result};
use reflectbump::bench::BenchOptions;
use reflectbump::scene::Setup;

use super::parse;
use crate::{context, Cli};

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The run's folder: table.txt, bench.json (every frame and figure), frames.csv, the plots;
    /// devices.txt and devices.json for two devices, compare.txt and compare.json for --compare.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// A smoke run of a few seconds (256x256, few frames).
    #[arg(long)]
    quick: bool,
    /// Image size of the timed frames, WxH (default 3840x2160).
    #[arg(long, value_parser = parse::size)]
    size: Option<(u32, u32)>,
    /// Timed frames per variant.
    #[arg(long)]
    frames: Option<usize>,
    /// Only the variants whose name contains this (repeatable); the floors and `reflect`
    /// always run.
    #[arg(long, value_name = "PART")]
    only: Vec<String>,
    /// Skip the resolution sweep.
    #[arg(long)]
    no_sweep: bool,
    /// Where the timed variants run their per-vertex set-up (the vertex sweep runs both).
    #[arg(long, default_value = "cpu", value_parser = parse::named::<Setup>())]
    setup: Setup,
    /// Skip the vertex sweep (set-up cost against vertex count).
    #[arg(long)]
    no_vertex_sweep: bool,
    /// Re-time the variants here and compare each with this saved bench.json (frames of two
    /// runs): exit 1 when any variant is `slower` beyond --threshold.
    #[arg(long, value_name = "OLD/bench.json")]
    compare: Option<PathBuf>,
    /// How far from 1 a ratio's 95 % interval must lie for `slower` or `faster` (a fraction;
    /// default: this VM's run-to-run noise floor for --compare, docs/bench.md, and 0 for two
    /// devices timed in the same rounds).
    #[arg(long, value_name = "FRACTION")]
    threshold: Option<f64>,
}

/// The run-to-run drift of a variant's median on the 2-core VM the suite is developed on: the
/// 95th percentile of the threshold 20 quick runs of one binary needed against a saved one
/// (examples/bench_noise.rs; docs/bench.md, "Comparing: two devices, two runs").
const ACROSS_RUNS_NOISE: f64 = 0.21;

fn options(a: &BenchArgs) -> Result<BenchOptions> {
    let mut o = if a.quick {
        BenchOptions::quick()
    } else {
        BenchOptions::full()
    };
    if let Some((w, h)) = a.size {
        (o.width, o.height) = (w, h);
    }
    o.only.clone_from(&a.only);
    if a.no_sweep {
        o.sweep_sizes.clear();
    }
    o.setup = a.setup;
    if a.no_vertex_sweep {
        o.torus_segments.clear();
        o.patch_grids.clear();
    }
    if let Some(n) = a.frames {
        if n == 0 {
            bail!("--frames must be at least 1");
        }
        o.frames = n;
    }
    Ok(o)
}

pub fn run(cli: &Cli, a: &BenchArgs) -> Result<u8> {
    let o = options(a)?;
    if let Some(t) = a.threshold {
        if !(0.0..10.0).contains(&t) {
            bail!("--threshold {t} is not a fraction in [0, 10), e.g. 0.05 for 5 %");
        }
    }
    if cli.device.len() > 2 {
        bail!(
            "bench compares two devices at most; --device is given {} times",
            cli.device.len()
        );
    }
    if cli.device.len() == 2 {
        return run_two_devices(cli, a, &o);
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
    report.write(&a.out)?;
    println!(
        "report -> {} (table.txt, bench.json, frames.csv, speed-vs-error.png/.svg)",
        a.out.display()
    );
    let mut slower = false;
    if let Some(old) = &a.compare {
        let threshold = a.threshold.unwrap_or(ACROSS_RUNS_NOISE);
        let pair = reflectbump::bench::compare_with_saved(&report, old, threshold)?;
        print!("\n{}", pair.table());
        pair.write(&a.out, "compare")?;
        slower = pair.any_slower();
    }
    Ok(u8::from(ctx.message_count() > 0 || slower))
}

/// `--device A --device B`: both devices timed in one run, frames interleaved.
fn run_two_devices(cli: &Cli, a: &BenchArgs, o: &BenchOptions) -> Result<u8> {
    let open = |name: &str| {
        let mut options = crate::context_options(cli, false);
        options.device = Some(name.to_string());
        reflectbump::vk::Context::new(&options)
    };
    let (ca, cb) = (open(&cli.device[0])?, open(&cli.device[1])?);
    for ctx in [&ca, &cb] {
        reflectbump::check_size(o.width, o.height, &ctx.info)?;
    }
    let bar = indicatif::ProgressBar::new(1);
    let pair = reflectbump::bench::run_pair(
        &ca,
        &cb,
        o,
        a.threshold.unwrap_or(0.0),
        |what, done, total| {
            bar.set_length(total);
            bar.set_position(done);
            bar.set_message(what.to_string());
        },
    )?;
    bar.finish_and_clear();
    print!("{}", pair.table());
    pair.write(&a.out, "devices")?;
    println!("report -> {} (devices.txt, devices.json)", a.out.display());
    Ok(u8::from(ca.message_count() + cb.message_count() > 0))
}
