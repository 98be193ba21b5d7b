//! The `reflectbump` command line: parse, call the library, map the outcome to an exit code:
//! 0 all good, 1 a failure or regression, 2 (conform) only unexpected improvements over the
//! baseline, 3 the command could not run (bad input, no driver, no device).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};

use reflectbump::model::Filter;
use reflectbump::program::{ReflectForm, Technique};
use reflectbump::scene::{Scene, SceneKind};
use reflectbump::texture::NormalFormat;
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
    /// Device index or name substring (see `reflectbump devices`).
    #[arg(long, global = true)]
    pub(crate) device: Option<String>,
    /// Leave an optional device feature off even where the device has it (shaderFloat16,
    /// pipelineStatisticsQuery; repeatable): the cases that need it report NotSupported.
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
    Conform(cli::conform::ConformArgs),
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

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size {s:?} is not WxH with positive integers, e.g. 512x512");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(format!("size {s:?}: width and height must be at least 1"));
    }
    Ok((w, h))
}

pub(crate) fn context(cli: &Cli, verbose: bool) -> Result<Context> {
    Context::new(&ContextOptions {
        validation: cli.validation,
        device: cli.device.clone(),
        verbose,
        window_extensions: Vec::new(),
        disabled_features: cli.disabled_features.clone(),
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
        Command::Conform(args) => cli::conform::conform_command(cli, args),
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
