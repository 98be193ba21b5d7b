//! `reflectbump bench`: every technique and variant timed against the floors, with its error.

use std::path::PathBuf;

use anyhow::{bail, Result};
use reflectbump::bench::BenchOptions;
use reflectbump::scene::Setup;

use super::parse;
use crate::{context, Cli};

#[derive(clap::Args)]
pub struct BenchArgs {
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
    #[arg(long, default_value = "cpu", value_enum)]
    setup: Setup,
    /// Skip the vertex sweep (set-up cost against vertex count).
    #[arg(long)]
    no_vertex_sweep: bool,
}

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
    Ok(u8::from(ctx.message_count() > 0))
}
