//! `reflectbump view`: a scene in a window.

use anyhow::Result;
use model::program::{LodMode, Technique};
use model::texture::NormalFormat;
use reflectbump::scene::Setup;
use reflectbump::scene::{Scene, SceneKind};
use reflectbump::vk::swapchain::PresentMode;

use super::parse;
use crate::Cli;

#[derive(clap::Args)]
pub struct ViewArgs {
    /// A built-in scene.
    #[arg(default_value = "torus", value_parser = parse::named::<SceneKind>())]
    scene: SceneKind,
    #[arg(long, default_value = "reflect", value_parser = parse::named::<Technique>())]
    technique: Technique,
    #[arg(long, default_value = "hilo16", value_parser = parse::named::<NormalFormat>())]
    format: NormalFormat,
    /// Window size, WxH.
    #[arg(long, default_value = "512x512", value_parser = parse::size)]
    size: (u32, u32),
    /// The present mode (fifo is the one every surface has).
    #[arg(long, default_value = "fifo", value_parser = parse::named::<PresentMode>())]
    present_mode: PresentMode,
    /// Commands run one per frame, e.g. "rotate 30; technique offset; screenshot a.png; quit".
    #[arg(long)]
    script: Option<String>,
    /// Where the per-vertex set-up runs: with gpu, a drag rewrites only the slot's uniform
    /// block region.
    #[arg(long, default_value = "cpu", value_parser = parse::named::<Setup>())]
    setup: Setup,
    /// Every stage texture with its mip chain, sampled with implicit LOD (`--mipmaps false`
    /// shows the single-level aliasing).
    #[arg(long, value_name = "BOOL", default_value_t = true, action = clap::ArgAction::Set)]
    mipmaps: bool,
    /// How the dependent lookups take their LOD: `implicit` (texture) or `gradients`
    /// (textureGrad with the chain rule's derivatives).
    #[arg(long, default_value = "implicit", value_parser = parse::named::<LodMode>())]
    lod: LodMode,
}

pub fn run(cli: &Cli, a: &ViewArgs) -> Result<u8> {
    let mut scene = Scene::new(a.scene, a.technique, a.format, a.size.0, a.size.1)?;
    scene.setup = a.setup;
    scene.mipmaps = a.mipmaps;
    scene.lod = a.lod;
    let script = match &a.script {
        Some(s) => reflectbump::view::parse_script(s)?,
        None => Vec::new(),
    };
    let messages = reflectbump::view::run(reflectbump::view::ViewOptions {
        scene,
        present_mode: a.present_mode.vk(),
        script,
        validation: cli.validation,
        device: cli.device.first().cloned(),
    })?;
    if messages > 0 {
        eprintln!("{messages} validation messages");
    }
    Ok(u8::from(messages > 0))
}
