//! The viewer's Vulkan objects: the window's surface and swapchain, the per-frame command
//! buffers and synchronisation, and the same `Renderer` as the headless path.

use anyhow::{Context as _, Result};
use ash::vk;
use winit::event_loop::ActiveEventLoop;
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::Window;

use super::{ViewOptions, FRAMES_IN_FLIGHT};
use crate::scene::Scene;
use crate::vk::memory::Buffer;
use crate::vk::swapchain::Swapchain;
use crate::vk::timing::TimestampPair;
use crate::vk::{Context, ContextOptions};
use crate::{renderer, Prepared};

/// What one frame in flight owns: the command buffer, the semaphore the acquire signals, the
/// fence the submission signals, and the per-frame data the next frame must not overwrite
/// while this one runs: its timestamps and its copy of the vertices.
pub(super) struct FrameSync {
    pub(super) cmd: vk::CommandBuffer,
    pub(super) acquired: vk::Semaphore,
    pub(super) done: vk::Fence,
    pub(super) timestamps: TimestampPair,
    /// Written since the slot's last fence wait: its timestamps hold a finished frame.
    pub(super) timed: bool,
    pub(super) vertices: Option<Buffer>,
    /// The `Gpu::placement` generation `vertices` holds.
    pub(super) placed: u64,
    /// The `Gpu::built` generation `vertices` holds (the GPU set-up's object-space vertices
    /// change only with a rebuild).
    pub(super) built: u64,
}

/// What the viewer did, printed when it closes and with each screenshot: the tests read it to
/// see that drags rebuild nothing and that frames overlap.
#[derive(Default)]
pub(super) struct ViewStats {
    pub(super) frames: u64,
    /// Frames submitted while the previous frame was still on the GPU.
    pub(super) overlapped: u64,
    /// Renderers built (pipeline, textures): start, technique, format, probe, resize.
    pub(super) rebuilds: u64,
    /// Vertex-buffer writes after a turn.
    pub(super) uploads: u64,
    /// GPU time of the last finished frame, from its own timestamps.
    pub(super) gpu_ms: Option<f64>,
}

impl std::fmt::Display for ViewStats {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "frames {}, overlapped {}, rebuilds {}, uploads {}",
            self.frames, self.overlapped, self.rebuilds, self.uploads
        )?;
        match self.gpu_ms {
            Some(ms) => write!(f, ", gpu_ms {ms:.3}"),
            None => Ok(()),
        }
    }
}

pub(super) struct Gpu {
    pub(super) ctx: Context,
    pub(super) window: Window,
    pub(super) surface_loader: ash::khr::surface::Instance,
    pub(super) surface: vk::SurfaceKHR,
    pub(super) swapchain: Option<Swapchain>,
    /// One per swapchain image: presentation waits on the image's own semaphore.
    pub(super) rendered: Vec<vk::Semaphore>,
    pub(super) frames: Vec<FrameSync>,
    pub(super) frame: usize,
    pub(super) prepared: Prepared,
    /// Bumped by every turn; a slot whose `placed` differs rewrites its vertices (or, with
    /// the GPU set-up, its block region).
    pub(super) placement: u64,
    /// Bumped by every rebuild of the prepared scene.
    pub(super) built: u64,
    pub(super) renderer: Option<crate::render::Renderer>,
    pub(super) screenshot: Option<Buffer>,
    pub(super) stats: ViewStats,
}

impl Gpu {
    pub(super) fn new(event_loop: &ActiveEventLoop, o: &ViewOptions) -> Result<Self> {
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
        let frames = (0..FRAMES_IN_FLIGHT)
            .map(|_| FrameSync::new(&ctx))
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
            placement: 0,
            built: 0,
            renderer: None,
            screenshot: None,
            stats: ViewStats::default(),
        };
        gpu.recreate(o.present_mode, None)?;
        Ok(gpu)
    }

    /// (Re)creates the swapchain at the window's size, and the renderer at the swapchain's.
    pub(super) fn recreate(
        &mut self,
        present_mode: vk::PresentModeKHR,
        probe: Option<usize>,
    ) -> Result<()> {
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
    pub(super) fn rebuild(&mut self, scene: Scene, probe: Option<usize>) -> Result<()> {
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
        self.stats.rebuilds += 1;
        // The technique or the size may change the vertices: every slot rewrites its copy.
        self.placement += 1;
        self.built += 1;
        Ok(())
    }

    /// Turns the object by `y` degrees about the vertical axis and `x` about the horizontal
    /// one: only the vertices change, so the renderer (pipeline, textures) stays, nothing
    /// waits for the GPU, and each slot picks the new vertices up at its next frame.
    pub(super) fn turn(&mut self, y: f64, x: f64) -> Result<()> {
        let mut placement = self.prepared.scene.placement;
        placement.rotate_y_degrees += y;
        placement.rotate_x_degrees += x;
        self.prepared.place(placement)?;
        self.placement += 1;
        Ok(())
    }

    /// A host-visible buffer the size of the swapchain image, for a screenshot.
    pub(super) fn ensure_screenshot_buffer(&mut self) -> Result<()> {
        let extent = self.swapchain.as_ref().context("swapchain")?.extent;
        let bytes = u64::from(extent.width) * u64::from(extent.height) * 4;
        if self.screenshot.as_ref().is_some_and(|b| b.size == bytes) {
            return Ok(());
        }
        if let Some(b) = self.screenshot.take() {
            b.destroy(&self.ctx);
        }
        self.screenshot = Some(Buffer::new(
            &self.ctx,
            "screenshot",
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            gpu_allocator::MemoryLocation::GpuToCpu,
        )?);
        Ok(())
    }

    pub(super) fn destroy(mut self) {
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
            for s in &self.rendered {
                device.destroy_semaphore(*s, None);
            }
        }
        for f in std::mem::take(&mut self.frames) {
            f.destroy(&self.ctx);
        }
        if let Some(sc) = self.swapchain.take() {
            sc.destroy();
        }
        // SAFETY: made from this parent; no pending GPU work uses it (submissions are waited for).
        unsafe { self.surface_loader.destroy_surface(self.surface, None) };
        // The context (device, instance) drops last.
    }
}

impl FrameSync {
    fn new(ctx: &Context) -> Result<Self> {
        let device = &ctx.device;
        let cmd = ctx.allocate_command_buffer()?;
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let acquired =
            unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .context("vkCreateSemaphore")?;
        // Signalled, so the first wait on it returns at once.
        let fence_info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
        // SAFETY: the create info and what it points to outlive the call; the parent is alive.
        let done = unsafe { device.create_fence(&fence_info, None) }.context("vkCreateFence")?;
        Ok(Self {
            cmd,
            acquired,
            done,
            timestamps: TimestampPair::new(ctx)?,
            timed: false,
            vertices: None,
            placed: u64::MAX,
            built: u64::MAX,
        })
    }

    /// Writes the vertex buffer's `bytes` (the set-up's `Vertex`es or the GPU set-up's
    /// `ObjectVertex`es) into this slot's buffer (made or regrown as needed). Only called
    /// after the slot's fence wait: no frame is reading the buffer.
    pub(super) fn upload(&mut self, ctx: &Context, bytes: &[u8]) -> Result<()> {
        if self.vertices.as_ref().map(|b| b.size) != Some(bytes.len() as u64) {
            if let Some(old) = self.vertices.take() {
                old.destroy(ctx);
            }
            self.vertices = Some(Buffer::new(
                ctx,
                "viewer vertices",
                bytes.len() as u64,
                vk::BufferUsageFlags::VERTEX_BUFFER,
                gpu_allocator::MemoryLocation::CpuToGpu,
            )?);
        }
        let buffer = self.vertices.as_mut().context("vertex buffer")?;
        // Host write -> vertex-input read: the memory is HOST_COHERENT and the write precedes
        // the vkQueueSubmit that draws from it, which makes it visible to the device (Vulkan
        // "Host Write Ordering Guarantees"); no barrier is needed.
        buffer.mapped_mut()?[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    fn destroy(self, ctx: &Context) {
        let device = &ctx.device;
        // SAFETY: made from this parent; the caller waited for the device to be idle.
        unsafe {
            device.destroy_semaphore(self.acquired, None);
            device.destroy_fence(self.done, None);
            device.free_command_buffers(ctx.command_pool, &[self.cmd]);
        }
        self.timestamps.destroy(ctx);
        if let Some(b) = self.vertices {
            b.destroy(ctx);
        }
    }
}
