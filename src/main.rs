//! The `reflectbump` command line: parse, call the library, map the outcome to an exit code.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context as _, Result};
use clap::{Parser, Subcommand};

use reflectbump::program::Technique;
use reflectbump::scene::{Scene, SceneKind};
use reflectbump::texture::NormalFormat;
use reflectbump::vk::{Context, ContextOptions};

#[derive(Parser)]
#[command(
    version,
    about = "Texture-shader reflective bump mapping on Vulkan, checked against a CPU model"
)]
struct Cli {
    /// Enable VK_LAYER_KHRONOS_validation (package vulkan-validationlayers).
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
        /// quad, sphere, torus or patch.
        scene: String,
        /// per-vertex, offset, offset-scale, dot-texture-2d or reflect.
        #[arg(long, default_value = "reflect")]
        technique: String,
        #[arg(long, default_value = "rgb8", value_parser = parse_format)]
        format: NormalFormat,
        /// Image size, WxH.
        #[arg(long, default_value = "512x512", value_parser = parse_size)]
        size: (u32, u32),
        #[arg(long, default_value = "out/render.png")]
        out: PathBuf,
    },
    /// Write the contact sheet of every scene x technique, and the constant-matrix measurements.
    Gallery {
        #[arg(long, default_value = "out/gallery")]
        out: PathBuf,
        /// Tile size in pixels.
        #[arg(long, default_value_t = 192)]
        tile: u32,
    },
    /// Run every scene x technique x normal format on the device against the CPU model.
    Conform {
        /// Where failing cases write result, reference and error-mask PNGs.
        #[arg(long, default_value = "out/conform")]
        out: PathBuf,
        #[arg(long, default_value = "256x256", value_parser = parse_size)]
        size: (u32, u32),
    },
}

fn parse_format(s: &str) -> Result<NormalFormat, String> {
    NormalFormat::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| format!("unknown normal format {s:?}; the formats are: rgb8, hilo16"))
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size {s:?} is not WxH with positive integers, e.g. 512x512");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 {
        return Err(format!("size {s:?}: width and height must be at least 1"));
    }
    Ok((w, h))
}

fn context(cli: &Cli) -> Result<Context> {
    Context::new(&ContextOptions {
        validation: cli.validation,
        device: cli.device.clone(),
        verbose: true,
    })
}

fn run(cli: &Cli) -> Result<bool> {
    match &cli.command {
        Command::Devices => {
            let devices = reflectbump::vk::context::list_devices(cli.validation)?;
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
            Ok(true)
        }
        Command::Render {
            scene,
            technique,
            format,
            size,
            out,
        } => {
            let kind = SceneKind::parse(scene)?;
            let technique = Technique::parse(technique)?;
            let scene = Scene::new(kind, technique, *format, size.0, size.1)?;
            let ctx = context(cli)?;
            let prepared = reflectbump::Prepared::new(&scene);
            let frame = reflectbump::render(&ctx, &prepared)?;
            reflectbump::report::write_png(out, frame.width, frame.height, &frame.rgba)?;
            println!(
                "{} -> {} ({:.3} GPU ms on {})",
                scene.name(),
                out.display(),
                frame.gpu_ms,
                ctx.info.name
            );
            Ok(ctx.message_count() == 0)
        }
        Command::Gallery { out, tile } => {
            if *tile == 0 {
                bail!("--tile must be at least 1 pixel");
            }
            let ctx = context(cli)?;
            for line in reflectbump::gallery::write_gallery(&ctx, out, *tile)? {
                println!("{line}");
            }
            Ok(ctx.message_count() == 0)
        }
        Command::Conform { out, size } => {
            let ctx = context(cli)?;
            println!("device: {} ({})", ctx.info.name, ctx.info.driver_info);
            let mut all_passed = true;
            for scene in reflectbump::conformance_scenes(size.0, size.1) {
                {
                    let outcome = reflectbump::run_case(&ctx, &scene)
                        .with_context(|| format!("case {}", scene.name()))?;
                    let c = &outcome.comparison;
                    let verdict = if c.passed() { "Pass" } else { "Fail" };
                    println!(
                        "{verdict:4} {:24} max_err {:3} mean_err {:.4} failed {:5} candidate_accepted {:5} \
                         (corner {:3}) f32_vs_f64 {:3} gpu_ms {:.3}",
                        outcome.name,
                        c.max_error,
                        c.mean_error,
                        c.failed,
                        c.candidate_accepted,
                        c.any_accepted,
                        outcome.reference_vs_truth,
                        outcome.gpu_ms
                    );
                    if !c.passed() {
                        all_passed = false;
                        let dir = out.join(&outcome.name);
                        reflectbump::report::write_failure_artefacts(&dir, &outcome)?;
                        println!("     artefacts in {}", dir.display());
                    }
                }
            }
            if ctx.message_count() > 0 {
                println!("Fail: {} validation messages", ctx.message_count());
                all_passed = false;
            }
            Ok(all_passed)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
