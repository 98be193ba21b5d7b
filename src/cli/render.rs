//! `reflectbump render` and `reflectbump gallery`: pictures, with the probes and their stage
//! bounds on request.

use std::path::PathBuf;

use anyhow::{bail, Result};
use model::program::{LodMode, ReflectForm, Technique};
use model::texture::NormalFormat;
use model::TextureFilter;
use reflectbump::scene::{Scene, SceneKind, Setup};

use super::parse;
use crate::{context, Cli};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// A built-in scene.
    #[arg(required_unless_present = "scene_file", value_parser = parse::named::<SceneKind>())]
    scene: Option<SceneKind>,
    /// A scene file (TOML) instead of a built-in scene.
    #[arg(long = "scene", value_name = "FILE", conflicts_with = "scene")]
    scene_file: Option<PathBuf>,
    /// The technique (its texture-shader program).
    #[arg(long, default_value = "reflect", value_parser = parse::named::<Technique>())]
    technique: Technique,
    #[arg(long, default_value = "rgb8", value_parser = parse::named::<NormalFormat>())]
    format: NormalFormat,
    /// Texture filtering: within a level, and between levels where the textures have mips.
    #[arg(long, visible_alias = "filter", default_value = "linear", value_parser = parse::named::<TextureFilter>())]
    sampling: TextureFilter,
    /// Every stage texture with its mip chain, sampled with implicit LOD: on for a built-in
    /// scene unless `--mipmaps false`; a scene file's own `mipmaps` key unless given.
    #[arg(long, value_name = "BOOL")]
    mipmaps: Option<bool>,
    /// How the dependent lookups take their LOD (overrides a scene file's `lod`).
    #[arg(long, value_parser = parse::named::<LodMode>())]
    lod: Option<LodMode>,
    /// Image size, WxH.
    #[arg(long, default_value = "512x512", value_parser = parse::size)]
    size: (u32, u32),
    #[arg(long, default_value = "out/render.png")]
    out: PathBuf,
    /// Also write the stages' probe images (OpenEXR, RGBA32F) into this folder.
    #[arg(long, value_name = "DIR")]
    probes: Option<PathBuf>,
    /// The reflect stage's formulation.
    #[arg(long, default_value = "division", value_parser = parse::named::<ReflectForm>())]
    form: ReflectForm,
    /// Where the per-vertex set-up runs (overrides a scene file's `setup`).
    #[arg(long, value_parser = parse::named::<Setup>())]
    setup: Option<Setup>,
}

#[derive(clap::Args)]
pub struct GalleryArgs {
    #[arg(long, default_value = "out/gallery")]
    out: PathBuf,
    /// Tile size in pixels.
    #[arg(long, default_value_t = 192)]
    tile: u32,
}

fn scene(a: &RenderArgs) -> Result<Scene> {
    let mut scene = built_or_loaded(a)?;
    if let Some(setup) = a.setup {
        scene.setup = setup;
        scene.validate()?;
    }
    if let Some(m) = a.mipmaps {
        scene.mipmaps = m;
    }
    if let Some(lod) = a.lod {
        scene.lod = lod;
    }
    Ok(scene)
}

fn built_or_loaded(a: &RenderArgs) -> Result<Scene> {
    match (a.scene, &a.scene_file) {
        (_, Some(file)) => Scene::load(file),
        (Some(kind), None) => {
            let mut s = Scene::new(kind, a.technique, a.format, a.size.0, a.size.1)?;
            s.filter = a.sampling;
            s.mipmaps = true;
            s.reflect_form = a.form;
            Ok(s)
        }
        (None, None) => bail!("name a built-in scene or give --scene FILE"),
    }
}

pub fn run(cli: &Cli, a: &RenderArgs) -> Result<u8> {
    let scene = scene(a)?;
    let mut prepared = reflectbump::Prepared::new(&scene)?;
    let ctx = context(cli, true)?;
    let frame = match &a.probes {
        Some(dir) => {
            let frame = reflectbump::render_with_probes(&ctx, &prepared)?;
            for path in reflectbump::report::write_probes(dir, &frame)? {
                println!("probe -> {}", path.display());
            }
            if frame.vertex_probe.is_some() {
                reflectbump::conform::write_vertex_csv(dir, &prepared, &frame)?;
                println!("vertex stage -> {}", dir.join("vertex.csv").display());
            }
            // The GPU set-up's vertex stage first; the fragment stages then read its outputs.
            let vertex = frame
                .vertex_probe
                .as_ref()
                .and_then(|gpu| prepared.judge_vertices(gpu));
            if let Some(probes) = frame.probes.as_ref() {
                let report = reflectbump::model_frame(&prepared, &ctx.info).check_probes(probes);
                for s in vertex.iter().chain(&report.stages) {
                    println!(
                        "  stage {:8} checked {:6} max observed {:.3e} observed/allowed {:.3}",
                        s.stage, s.checked, s.max_observed, s.max_ratio
                    );
                }
            }
            frame
        }
        None => reflectbump::render(&ctx, &prepared)?,
    };
    reflectbump::report::write_png(&a.out, frame.width, frame.height, &frame.rgba)?;
    println!("program: {}", scene.technique.describe());
    println!(
        "{} -> {} ({:.3} GPU ms on {})",
        reflectbump::conform::case_name(&scene),
        a.out.display(),
        frame.gpu_ms,
        ctx.info.name
    );
    Ok(u8::from(ctx.message_count() > 0))
}

pub fn gallery(cli: &Cli, a: &GalleryArgs) -> Result<u8> {
    if a.tile == 0 {
        bail!("--tile must be at least 1 pixel");
    }
    let ctx = context(cli, true)?;
    for line in reflectbump::gallery::write_gallery(&ctx, &a.out, a.tile)? {
        println!("{line}");
    }
    Ok(u8::from(ctx.message_count() > 0))
}
