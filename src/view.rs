//! `reflectbump view`: the scene in a window (winit + ash-window), drawn by the same `Renderer`
//! as the headless path and blitted into a swapchain image. A script of commands can drive it,
//! for tests under Xvfb.

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};
use ash::vk;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

use crate::program::{ReflectForm, Technique};
use crate::scene::{BumpScale, Scene};
use crate::texture::NormalFormat;
use crate::vk::swapchain::Swapchain;
use crate::vk::sync::{image_barrier, pipeline_barrier};
use crate::vk::{Context, ContextOptions};
use crate::{renderer, Prepared};

/// Frames the CPU may record ahead of the GPU.
const FRAMES_IN_FLIGHT: usize = 2;

pub const KEY_MAP: &str = "\
keys: drag = turn the object | T technique | F normal format | R reflect formulation |
      B bump scale | P probe view (operand, dots, eye, lookup, off) | S screenshot | Esc quit";

/// One scripted step.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    Rotate(f64),
    Technique(Technique),
    Format(NormalFormat),
    Form(ReflectForm),
    Probe(Option<usize>),
    Screenshot(PathBuf),
    Resize(u32, u32),
    Quit,
}

/// Parses `rotate 30; technique offset; screenshot a.png; resize 300x200; quit`.
pub fn parse_script(s: &str) -> Result<Vec<Step>> {
    s.split(';')
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(|c| {
            let (cmd, arg) = c.split_once(' ').map(|(a, b)| (a, b.trim())).unwrap_or((c, ""));
            Ok(match cmd {
                "rotate" => Step::Rotate(arg.parse().with_context(|| format!("rotate {arg:?}: degrees expected"))?),
                "technique" => Step::Technique(Technique::parse(arg)?),
                "format" => Step::Format(
                    NormalFormat::ALL.into_iter().find(|f| f.name() == arg).with_context(|| format!("unknown format {arg:?}"))?,
                ),
                "form" => Step::Form(
                    ReflectForm::ALL.into_iter().find(|f| f.name() == arg).with_context(|| format!("unknown formulation {arg:?}"))?,
                ),
                "probe" => Step::Probe(match arg {
                    "off" => None,
                    n => Some(n.parse::<usize>().ok().filter(|i| (1..=4).contains(i)).with_context(|| format!("probe {n:?}: 1..4 or off"))?),
                }),
                "screenshot" if !arg.is_empty() => Step::Screenshot(arg.into()),
                "resize" => {
                    let (w, h) = arg.split_once('x').with_context(|| format!("resize {arg:?}: WxH expected"))?;
                    Step::Resize(w.parse()?, h.parse()?)
                }
                "quit" => Step::Quit,
                other => bail!(
                    "unknown script command {other:?}; the commands are rotate DEG, technique NAME, format NAME, \
                     form NAME, probe N|off, screenshot FILE, resize WxH, quit"
                ),
            })
        })
        .collect()
}

pub struct ViewOptions {
    pub scene: Scene,
    pub present_mode: vk::PresentModeKHR,
    pub script: Vec<Step>,
    pub validation: bool,
    pub device: Option<String>,
}

/// Per-frame synchronisation: the command buffer, the semaphore the acquire signals and the
/// fence the submission signals.
struct FrameSync {
    cmd: vk::CommandBuffer,
    acquired: vk::Semaphore,
    done: vk::Fence,
}

struct Gpu {
    ctx: Context,
    window: Window,
    surface_loader: ash::khr::surface::Instance,
    surface: vk::SurfaceKHR,
    swapchain: Option<Swapchain>,
    /// One per swapchain image: presentation waits on the image's own semaphore.
    rendered: Vec<vk::Semaphore>,
    frames: Vec<FrameSync>,
    frame: usize,
    prepared: Prepared,
    renderer: Option<crate::render::Renderer>,
    screenshot: Option<crate::vk::memory::Buffer>,
}

struct App {
    options: ViewOptions,
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    step: usize,
    probe: Option<usize>,
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    pending_screenshot: Option<PathBuf>,
    dirty: bool,
    validation_messages: usize,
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
        app.validation_messages = gpu.ctx.message_count();
        gpu.destroy();
    }
    match app.error {
        Some(e) => Err(e),
        None => Ok(app.validation_messages),
    }
}

impl Gpu {
    fn new(event_loop: &ActiveEventLoop, o: &ViewOptions) -> Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("reflectbump")
            .with_inner_size(winit::dpi::PhysicalSize::new(o.scene.width, o.scene.height));
        let window = event_loop
            .create_window(attributes)
            .context("create the window")?;
        let display = window.display_handle().context("display handle")?.as_raw();
        let handle = window.window_handle().context("window handle")?.as_raw();
        let extensions = ash_window::enumerate_required_extensions(display)
            .context("the surface extensions this display needs")?;
        // The same device set-up as the headless path, plus the window's surface extensions.
        let ctx = Context::new(&ContextOptions {
            validation: o.validation,
            device: o.device.clone(),
            verbose: true,
            window_extensions: extensions.to_vec(),
            disabled_features: Vec::new(),
        })?;
        let surface =
            // SAFETY: the handles come from a live winit window, which outlives the surface.
            unsafe { ash_window::create_surface(&ctx.entry, &ctx.instance, display, handle, None) }
                .context("vkCreate*SurfaceKHR")?;
        let surface_loader = ash::khr::surface::Instance::new(&ctx.entry, &ctx.instance);
        let device = &ctx.device;
        let frames = (0..FRAMES_IN_FLIGHT)
            .map(|_| {
                let alloc = vk::CommandBufferAllocateInfo::default()
                    .command_pool(ctx.command_pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1);
                // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                let cmd = unsafe { device.allocate_command_buffers(&alloc) }
                    .context("vkAllocateCommandBuffers")?[0];
                let acquired =
                    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                    unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                        .context("vkCreateSemaphore")?;
                // Signalled, so the first wait on it returns at once.
                let fence_info =
                    vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
                let done =
                    // SAFETY: the create info and what it points to outlive the call; the parent is alive.
                    unsafe { device.create_fence(&fence_info, None) }.context("vkCreateFence")?;
                Ok(FrameSync {
                    cmd,
                    acquired,
                    done,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let prepared = Prepared::new(&o.scene)?;
        let mut gpu = Gpu {
            ctx,
            window,
            surface_loader,
            surface,
            swapchain: None,
            rendered: Vec::new(),
            frames,
            frame: 0,
            prepared,
            renderer: None,
            screenshot: None,
        };
        gpu.recreate(o.present_mode, None)?;
        Ok(gpu)
    }

    /// (Re)creates the swapchain at the window's size, and the renderer at the swapchain's.
    fn recreate(&mut self, present_mode: vk::PresentModeKHR, probe: Option<usize>) -> Result<()> {
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { self.ctx.device.device_wait_idle() }.context("vkDeviceWaitIdle")?;
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
        }
        let old = self.swapchain.take();
        let sc = Swapchain::new(
            &self.ctx,
            &self.surface_loader,
            self.surface,
            (size.width, size.height),
            present_mode,
            old.as_ref()
                .map_or(vk::SwapchainKHR::null(), |s| s.swapchain),
        )?;
        if let Some(old) = old {
            old.destroy();
        }
        for s in self.rendered.drain(..) {
            // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
            unsafe { self.ctx.device.destroy_semaphore(s, None) };
        }
        for _ in &sc.images {
            // SAFETY: the create info and what it points to outlive the call; the parent is alive.
            let s = unsafe {
                self.ctx
                    .device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .context("vkCreateSemaphore")?;
            self.rendered.push(s);
        }
        let mut scene = self.prepared.scene.clone();
        (scene.width, scene.height) = (sc.extent.width, sc.extent.height);
        self.swapchain = Some(sc);
        self.rebuild(scene, probe)
    }

    /// Prepares `scene` and a renderer for it (with probes when a probe is shown).
    fn rebuild(&mut self, scene: Scene, probe: Option<usize>) -> Result<()> {
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { self.ctx.device.device_wait_idle() }.context("vkDeviceWaitIdle")?;
        if let Some(r) = self.renderer.take() {
            r.destroy(&self.ctx);
        }
        self.prepared = Prepared::new(&scene)?;
        let textures_prepared = &self.prepared;
        let r = if probe.is_some() {
            crate::probe_renderer(&self.ctx, textures_prepared)?
        } else {
            renderer(&self.ctx, textures_prepared, None)?
        };
        self.renderer = Some(r);
        Ok(())
    }

    /// Draws a frame into the next swapchain image and presents it; with `shot`, also copies
    /// that image into a buffer and returns it as RGBA8.
    fn draw(
        &mut self,
        probe: Option<usize>,
        present_mode: vk::PresentModeKHR,
        shot: bool,
    ) -> Result<Option<(u32, u32, Vec<u8>)>> {
        let (Some(sc), Some(renderer)) = (&self.swapchain, &self.renderer) else {
            return Ok(None);
        };
        let device = &self.ctx.device;
        let f = &self.frames[self.frame];
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { device.wait_for_fences(&[f.done], true, u64::MAX) }.context("vkWaitForFences")?;
        // SAFETY: the swapchain and this slot's semaphore are alive, and the semaphore is
        // unsignalled: its last wait was in this slot's previous submission, which the fence
        // above has seen complete.
        let index = match unsafe {
            sc.loader
                .acquire_next_image(sc.swapchain, u64::MAX, f.acquired, vk::Fence::null())
        } {
            Ok((i, _suboptimal)) => i,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate(present_mode, probe)?;
                return Ok(None);
            }
            Err(e) => return Err(anyhow::Error::new(e).context("vkAcquireNextImageKHR")),
        };
        // SAFETY: the fence or device stays alive while waited on.
        unsafe { device.reset_fences(&[f.done]) }.context("vkResetFences")?;
        let image = sc.images[index as usize];
        let (source, _) = renderer.target(probe.unwrap_or(0)).context("target")?;
        let extent = sc.extent;
        let shot_bytes = u64::from(extent.width) * u64::from(extent.height) * 4;
        if shot
            && self
                .screenshot
                .as_ref()
                .is_none_or(|b| b.size != shot_bytes)
        {
            if let Some(b) = self.screenshot.take() {
                b.destroy(&self.ctx);
            }
            self.screenshot = Some(crate::vk::memory::Buffer::new(
                &self.ctx,
                "screenshot",
                shot_bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                gpu_allocator::MemoryLocation::GpuToCpu,
            )?);
        }
        let cmd = f.cmd;
        // SAFETY: this slot's fence was waited for above, so its command buffer is not in use;
        // it comes from a pool made with RESET_COMMAND_BUFFER.
        unsafe {
            device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .context("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device
                .begin_command_buffer(cmd, &begin)
                .context("vkBeginCommandBuffer")?;
        }
        renderer.record_into(&self.ctx, cmd);
        let colour = vk::ImageAspectFlags::COLOR;
        // Attachment writes -> blit reads on the target; the swapchain image's old contents
        // are discarded, and the blit waits for the acquire (the submission's wait stage).
        let to_blit = [
            image_barrier(
                source,
                colour,
                1,
                (
                    vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                    vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                ),
                (
                    vk::PipelineStageFlags2::BLIT,
                    vk::AccessFlags2::TRANSFER_READ,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                ),
            ),
            image_barrier(
                image,
                colour,
                1,
                (
                    vk::PipelineStageFlags2::BLIT,
                    vk::AccessFlags2::NONE,
                    vk::ImageLayout::UNDEFINED,
                ),
                (
                    vk::PipelineStageFlags2::BLIT,
                    vk::AccessFlags2::TRANSFER_WRITE,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                ),
            ),
        ];
        pipeline_barrier(device, cmd, &[], &to_blit);
        let layers = vk::ImageSubresourceLayers::default()
            .aspect_mask(colour)
            .layer_count(1);
        let corner = vk::Offset3D {
            x: extent.width as i32,
            y: extent.height as i32,
            z: 1,
        };
        let region = vk::ImageBlit::default()
            .src_subresource(layers)
            .src_offsets([vk::Offset3D::default(), corner])
            .dst_subresource(layers)
            .dst_offsets([vk::Offset3D::default(), corner]);
        // Same size, so NEAREST copies texel for texel; the blit converts RGBA to the
        // swapchain's BGRA.
        // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
        unsafe {
            device.cmd_blit_image(
                cmd,
                source,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::NEAREST,
            )
        };
        let mut present_src = (
            vk::PipelineStageFlags2::BLIT,
            vk::AccessFlags2::TRANSFER_WRITE,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        );
        if let (true, Some(buffer)) = (shot, &self.screenshot) {
            // Blit writes -> copy reads on the swapchain image.
            let to_copy = image_barrier(
                image,
                colour,
                1,
                present_src,
                (
                    vk::PipelineStageFlags2::COPY,
                    vk::AccessFlags2::TRANSFER_READ,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                ),
            );
            pipeline_barrier(device, cmd, &[], &[to_copy]);
            let copy = vk::BufferImageCopy::default()
                .image_subresource(layers)
                .image_extent(vk::Extent3D {
                    width: extent.width,
                    height: extent.height,
                    depth: 1,
                });
            // SAFETY: `cmd` is recording, and every handle it names outlives the submission.
            unsafe {
                device.cmd_copy_image_to_buffer(
                    cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.buffer,
                    &[copy],
                )
            };
            // Copy writes -> host reads of the screenshot.
            let to_host = crate::vk::sync::memory_barrier(
                (
                    vk::PipelineStageFlags2::COPY,
                    vk::AccessFlags2::TRANSFER_WRITE,
                ),
                (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
            );
            pipeline_barrier(device, cmd, &[to_host], &[]);
            present_src = (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_READ,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            );
        }
        // Last transfer -> presentation (the semaphore signal orders it for the engine).
        let to_present = image_barrier(
            image,
            colour,
            1,
            present_src,
            (
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
                vk::ImageLayout::PRESENT_SRC_KHR,
            ),
        );
        pipeline_barrier(device, cmd, &[], &[to_present]);
        // SAFETY: the buffer comes from this device's pool and no submission is using it.
        unsafe { device.end_command_buffer(cmd) }.context("vkEndCommandBuffer")?;

        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(f.acquired)
            .stage_mask(vk::PipelineStageFlags2::BLIT)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.rendered[index as usize])
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signals)];
        // SAFETY: recorded command buffers, semaphores and fence in the states the spec requires; all outlive the wait that follows.
        unsafe { device.queue_submit2(self.ctx.queue, &submit, f.done) }
            .context("vkQueueSubmit2")?;
        let swapchains = [sc.swapchain];
        let indices = [index];
        let wait = [self.rendered[index as usize]];
        let present = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: recorded command buffers, semaphores and fence in the states the spec requires; all outlive the wait that follows.
        let presented = unsafe { sc.loader.queue_present(self.ctx.queue, &present) };
        self.frame = (self.frame + 1) % FRAMES_IN_FLIGHT;

        // The title shows the GPU time once the frame is done; a screenshot waits for it anyway.
        let mut out = None;
        if shot {
            // SAFETY: the fence or device stays alive while waited on.
            unsafe { device.wait_for_fences(&[f.done], true, u64::MAX) }
                .context("vkWaitForFences")?;
            let bytes = self.screenshot.as_ref().expect("made above").mapped()?;
            let bgra = sc.format == vk::Format::B8G8R8A8_UNORM;
            let rgba: Vec<u8> = bytes
                .chunks_exact(4)
                .flat_map(|p| {
                    if bgra {
                        [p[2], p[1], p[0], p[3]]
                    } else {
                        [p[0], p[1], p[2], p[3]]
                    }
                })
                .collect();
            out = Some((extent.width, extent.height, rgba));
        }
        if let Ok(ms) = renderer.last_gpu_ms(&self.ctx) {
            self.window.set_title(&format!(
                "reflectbump: {} ({ms:.2} GPU ms)",
                crate::conform::case_name(&self.prepared.scene)
            ));
        }
        match presented {
            Ok(false) => {}
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate(present_mode, probe)?
            }
            Err(e) => return Err(anyhow::Error::new(e).context("vkQueuePresentKHR")),
        }
        Ok(out)
    }

    fn destroy(mut self) {
        let device = &self.ctx.device;
        // SAFETY: the fence or device stays alive while waited on.
        unsafe {
            let _ = device.device_wait_idle();
        }
        if let Some(r) = self.renderer.take() {
            r.destroy(&self.ctx);
        }
        if let Some(b) = self.screenshot.take() {
            b.destroy(&self.ctx);
        }
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe {
            for f in &self.frames {
                device.destroy_semaphore(f.acquired, None);
                device.destroy_fence(f.done, None);
                device.free_command_buffers(self.ctx.command_pool, &[f.cmd]);
            }
            for s in &self.rendered {
                device.destroy_semaphore(*s, None);
            }
        }
        if let Some(sc) = self.swapchain.take() {
            sc.destroy();
        }
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { self.surface_loader.destroy_surface(self.surface, None) };
        // The context (device, instance) drops last.
    }
}

/// The value after `current` in `all`, wrapping round.
fn cycle<T: Copy + PartialEq>(all: &[T], current: T) -> T {
    let i = all.iter().position(|x| *x == current).unwrap_or(0);
    all[(i + 1) % all.len()]
}

impl App {
    fn apply(&mut self, event_loop: &ActiveEventLoop, step: Step) -> Result<()> {
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        let mut scene = gpu.prepared.scene.clone();
        match step {
            Step::Rotate(d) => scene.placement.rotate_y_degrees += d,
            Step::Technique(t) => {
                // Scene::new names the valid techniques when this one does not apply; the
                // current camera and placement stay.
                Scene::new(scene.kind(), t, scene.normal_format, 1, 1)?;
                scene.technique = t;
            }
            Step::Format(f) => scene.normal_format = f,
            Step::Form(f) => scene.reflect_form = f,
            Step::Probe(p) => self.probe = p,
            Step::Screenshot(path) => {
                self.pending_screenshot = Some(path);
                return Ok(());
            }
            Step::Resize(w, h) => {
                let _ = gpu
                    .window
                    .request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                return Ok(());
            }
            Step::Quit => {
                event_loop.exit();
                return Ok(());
            }
        }
        gpu.rebuild(scene, self.probe)
    }

    fn next_key(&mut self, key: &str) -> Option<Step> {
        let scene = &self.gpu.as_ref()?.prepared.scene;
        Some(match key {
            "t" => Step::Technique(cycle(scene.kind().techniques(), scene.technique)),
            "f" => Step::Format(cycle(&NormalFormat::ALL, scene.normal_format)),
            "r" => Step::Form(cycle(&ReflectForm::ALL, scene.reflect_form)),
            "p" => Step::Probe(match self.probe {
                None => Some(1),
                Some(4) => None,
                Some(n) => Some(n + 1),
            }),
            "s" => Step::Screenshot(PathBuf::from("out/screenshot.png")),
            _ => return None,
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            match Gpu::new(event_loop, &self.options) {
                Ok(g) => {
                    self.gpu = Some(g);
                    self.dirty = true;
                }
                Err(e) => self.fail(event_loop, e),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(_) => {
                let (mode, probe) = (self.options.present_mode, self.probe);
                self.gpu
                    .as_mut()
                    .map_or(Ok(()), |g| g.recreate(mode, probe))
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let (Some((x, y)), Some(gpu)) = (self.drag, self.gpu.as_mut()) {
                    // A trackball of two angles: horizontal drag turns about y, vertical about x.
                    let mut scene = gpu.prepared.scene.clone();
                    scene.placement.rotate_y_degrees += (position.x - x) * 0.4;
                    scene.placement.rotate_x_degrees += (position.y - y) * 0.4;
                    self.drag = Some((position.x, position.y));
                    gpu.rebuild(scene, self.probe)
                } else {
                    Ok(())
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.drag = (state == ElementState::Pressed).then_some(self.cursor);
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match &event.logical_key {
                    Key::Named(NamedKey::Escape) => {
                        event_loop.exit();
                        Ok(())
                    }
                    Key::Character(c) if c.as_str() == "b" => {
                        let g = self.gpu.as_mut().expect("window events come after resumed");
                        let mut scene = g.prepared.scene.clone();
                        scene.bump = match scene.bump {
                            BumpScale::Normal => BumpScale::Large,
                            BumpScale::Large => BumpScale::Flat,
                            _ => BumpScale::Normal,
                        };
                        g.rebuild(scene, self.probe)
                    }
                    Key::Character(c) => match self.next_key(&c.to_lowercase()) {
                        Some(step) => self.apply(event_loop, step),
                        None => Ok(()),
                    },
                    _ => Ok(()),
                }
            }
            WindowEvent::RedrawRequested => {
                let shot = self.pending_screenshot.take();
                let (mode, probe) = (self.options.present_mode, self.probe);
                match self
                    .gpu
                    .as_mut()
                    .map(|g| g.draw(probe, mode, shot.is_some()))
                {
                    Some(Ok(Some((w, h, rgba)))) => {
                        let path = shot.expect("asked for");
                        crate::report::write_png(&path, w, h, &rgba)
                            .map(|()| println!("screenshot -> {}", path.display()))
                    }
                    Some(Ok(None)) => {
                        // No frame this time (swapchain recreated): ask again.
                        self.pending_screenshot = shot;
                        Ok(())
                    }
                    Some(Err(e)) => Err(e),
                    None => Ok(()),
                }
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // One scripted step per frame, each after the previous frame was drawn.
        if self.pending_screenshot.is_none() && self.step < self.options.script.len() {
            let step = self.options.script[self.step].clone();
            self.step += 1;
            if let Err(e) = self.apply(event_loop, step) {
                self.fail(event_loop, e);
                return;
            }
        }
        if let Some(g) = &self.gpu {
            g.window.request_redraw();
        }
    }
}
