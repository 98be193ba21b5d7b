//! `reflectbump view`: the scene in a window (winit + ash-window), drawn by the same `Renderer`
//! as the headless path and blitted into a swapchain image. A script of commands can drive it,
//! for tests under Xvfb.

//!
//! A file each: the script and key map (`script`), the Vulkan objects (`gpu`), one frame
//! (`frame`), the event handling (`app`).

mod app;
mod frame;
mod gpu;
mod script;

use anyhow::{bail, Context as _, Result};
use ash::vk;
use winit::event_loop::EventLoop;

use crate::scene::Scene;
use app::App;
pub use script::{parse_script, Step, KEY_MAP};

/// Frames the CPU may record ahead of the GPU.
const FRAMES_IN_FLIGHT: usize = 2;

pub struct ViewOptions {
    pub scene: Scene,
    pub present_mode: vk::PresentModeKHR,
    pub script: Vec<Step>,
    pub validation: bool,
    pub device: Option<String>,
}

/// Runs the viewer until the window closes or the script quits; returns the number of
/// validation messages.
pub fn run(options: ViewOptions) -> Result<usize> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        bail!(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set. Run `view` in a desktop session, \
             or under a virtual X server: `Xvfb :99 & DISPLAY=:99 reflectbump view`"
        );
    }
    let event_loop = EventLoop::new().context("cannot open the display (winit event loop)")?;
    let mut app = App {
        options,
        gpu: None,
        error: None,
        step: 0,
        probe: None,
        drag: None,
        cursor: (0.0, 0.0),
        pending_screenshot: None,
        dirty: false,
        validation_messages: 0,
    };
    println!("{KEY_MAP}");
    event_loop.run_app(&mut app).context("event loop")?;
    if let Some(gpu) = app.gpu.take() {
        println!("viewer: {}", gpu.stats);
        app.validation_messages = gpu.ctx.message_count();
        gpu.destroy();
    }
    match app.error {
        Some(e) => Err(e),
        None => Ok(app.validation_messages),
    }
}
